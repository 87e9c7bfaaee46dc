//! A minimal ONNX text encoder written from the few protobuf messages of the ONNX format it
//! needs, for the model cases of the bad-input catalogue: a graph with the bundled model's text
//! inputs whose embeddings have another size than the image encoder's.

use prost::Message;

#[derive(Clone, PartialEq, Message)]
struct ModelProto {
    #[prost(int64, tag = "1")]
    ir_version: i64,
    #[prost(message, optional, tag = "7")]
    graph: Option<GraphProto>,
    #[prost(message, repeated, tag = "8")]
    opset_import: Vec<OperatorSetIdProto>,
}

#[derive(Clone, PartialEq, Message)]
struct OperatorSetIdProto {
    #[prost(string, tag = "1")]
    domain: String,
    #[prost(int64, tag = "2")]
    version: i64,
}

#[derive(Clone, PartialEq, Message)]
struct GraphProto {
    #[prost(message, repeated, tag = "1")]
    node: Vec<NodeProto>,
    #[prost(string, tag = "2")]
    name: String,
    #[prost(message, repeated, tag = "5")]
    initializer: Vec<TensorProto>,
    #[prost(message, repeated, tag = "11")]
    input: Vec<ValueInfoProto>,
    #[prost(message, repeated, tag = "12")]
    output: Vec<ValueInfoProto>,
}

#[derive(Clone, PartialEq, Message)]
struct NodeProto {
    #[prost(string, repeated, tag = "1")]
    input: Vec<String>,
    #[prost(string, repeated, tag = "2")]
    output: Vec<String>,
    #[prost(string, tag = "3")]
    name: String,
    #[prost(string, tag = "4")]
    op_type: String,
    #[prost(message, repeated, tag = "5")]
    attribute: Vec<AttributeProto>,
}

#[derive(Clone, PartialEq, Message)]
struct AttributeProto {
    #[prost(string, tag = "1")]
    name: String,
    #[prost(int64, tag = "3")]
    i: i64,
    /// `AttributeType`: 2 is INT.
    #[prost(int32, tag = "20")]
    r#type: i32,
}

#[derive(Clone, PartialEq, Message)]
struct TensorProto {
    #[prost(int64, repeated, tag = "1")]
    dims: Vec<i64>,
    #[prost(int32, tag = "2")]
    data_type: i32,
    #[prost(float, repeated, tag = "4")]
    float_data: Vec<f32>,
    #[prost(string, tag = "8")]
    name: String,
}

#[derive(Clone, PartialEq, Message)]
struct ValueInfoProto {
    #[prost(string, tag = "1")]
    name: String,
    #[prost(message, optional, tag = "2")]
    r#type: Option<TypeProto>,
}

#[derive(Clone, PartialEq, Message)]
struct TypeProto {
    #[prost(message, optional, tag = "1")]
    tensor_type: Option<TensorTypeProto>,
}

#[derive(Clone, PartialEq, Message)]
struct TensorTypeProto {
    #[prost(int32, tag = "1")]
    elem_type: i32,
    #[prost(message, optional, tag = "2")]
    shape: Option<TensorShapeProto>,
}

#[derive(Clone, PartialEq, Message)]
struct TensorShapeProto {
    #[prost(message, repeated, tag = "1")]
    dim: Vec<Dimension>,
}

#[derive(Clone, PartialEq, Message)]
struct Dimension {
    #[prost(int64, optional, tag = "1")]
    dim_value: Option<i64>,
    #[prost(string, optional, tag = "2")]
    dim_param: Option<String>,
}

/// ONNX's element types.
const FLOAT: i32 = 1;
const INT64: i32 = 7;

/// A tensor of `elem_type` whose first dimension is the batch and whose others are `dims`
/// (`None`: a named dimension of no fixed size).
fn value(name: &str, elem_type: i32, dims: &[Option<i64>]) -> ValueInfoProto {
    let mut dim = vec![Dimension {
        dim_value: None,
        dim_param: Some("batch".into()),
    }];
    dim.extend(dims.iter().enumerate().map(|(i, &d)| Dimension {
        dim_value: d,
        dim_param: d.is_none().then(|| format!("d{i}")),
    }));
    ValueInfoProto {
        name: name.into(),
        r#type: Some(TypeProto {
            tensor_type: Some(TensorTypeProto {
                elem_type,
                shape: Some(TensorShapeProto { dim }),
            }),
        }),
    }
}

fn node(op_type: &str, input: &[&str], output: &str, attribute: Vec<AttributeProto>) -> NodeProto {
    NodeProto {
        input: input.iter().map(|s| s.to_string()).collect(),
        output: vec![output.into()],
        name: output.into(),
        op_type: op_type.into(),
        attribute,
    }
}

fn cast_to_float() -> Vec<AttributeProto> {
    vec![AttributeProto {
        name: "to".into(),
        i: FLOAT.into(),
        r#type: 2,
    }]
}

/// A text encoder with the inputs `input_ids` and `attention_mask` (`[batch, context]`, int64)
/// and the output `text_embeds` (`[batch, dim]`, f32): the sum of the two inputs times a fixed
/// matrix.
pub fn text_encoder(context: i64, dim: i64) -> Vec<u8> {
    encoder(context, dim, Some(dim))
}

/// [`text_encoder`] with the embedding size left out of the declared output shape, so that it
/// shows only when the graph runs.
pub fn text_encoder_of_undeclared_size(context: i64, dim: i64) -> Vec<u8> {
    encoder(context, dim, None)
}

fn encoder(context: i64, dim: i64, declared_dim: Option<i64>) -> Vec<u8> {
    let weights = TensorProto {
        dims: vec![context, dim],
        data_type: FLOAT,
        float_data: (0..context * dim).map(|i| (i % 7) as f32 * 0.1).collect(),
        name: "weights".into(),
    };
    let graph = GraphProto {
        node: vec![
            node("Cast", &["input_ids"], "ids", cast_to_float()),
            node("Cast", &["attention_mask"], "mask", cast_to_float()),
            node("Add", &["ids", "mask"], "tokens", Vec::new()),
            node("MatMul", &["tokens", "weights"], "text_embeds", Vec::new()),
        ],
        name: "tiny_text_encoder".into(),
        initializer: vec![weights],
        input: vec![
            value("input_ids", INT64, &[Some(context)]),
            value("attention_mask", INT64, &[Some(context)]),
        ],
        output: vec![value("text_embeds", FLOAT, &[declared_dim])],
    };
    ModelProto {
        ir_version: 8,
        graph: Some(graph),
        opset_import: vec![OperatorSetIdProto {
            domain: String::new(),
            version: 17,
        }],
    }
    .encode_to_vec()
}
