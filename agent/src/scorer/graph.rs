//! What a text encoder's ONNX graph says about the token ids it takes: the number of rows of
//! the embedding table its `input_ids` index.
//!
//! A token id past that table is an index out of range inside the runtime, which tract meets
//! with a panic that cannot unwind through the runtime's C interface (the process aborts), and
//! ONNX Runtime with an error in its own words. The scorer reads the table's size here, once,
//! and refuses a tokenizer (or a text) whose ids go past it, naming both files.
//!
//! Only the few fields of the ONNX protobuf messages this needs are declared (the names and tags
//! of `onnx.proto`, ONNX's own schema); every other field is skipped unread.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use prost::Message;

#[derive(Clone, PartialEq, Message)]
struct ModelProto {
    #[prost(message, optional, tag = "7")]
    graph: Option<GraphProto>,
}

#[derive(Clone, PartialEq, Message)]
struct GraphProto {
    #[prost(message, repeated, tag = "1")]
    node: Vec<NodeProto>,
    #[prost(message, repeated, tag = "5")]
    initializer: Vec<TensorProto>,
}

#[derive(Clone, PartialEq, Message)]
struct NodeProto {
    #[prost(string, repeated, tag = "1")]
    input: Vec<String>,
    #[prost(string, repeated, tag = "2")]
    output: Vec<String>,
    #[prost(string, tag = "4")]
    op_type: String,
}

#[derive(Clone, PartialEq, Message)]
struct TensorProto {
    #[prost(int64, repeated, tag = "1")]
    dims: Vec<i64>,
    #[prost(string, tag = "8")]
    name: String,
}

/// The operators that pass token ids on unchanged in value (a cast to another integer type, a
/// change of shape).
const PASS_IDS: [&str; 7] = [
    "Cast",
    "Identity",
    "Reshape",
    "Unsqueeze",
    "Squeeze",
    "Flatten",
    "Expand",
];

/// The embedding table that the graph input `input_ids` indexes: the name of the `Gather` node's
/// table and its number of rows, when the graph holds one (a table given as an initializer,
/// directly or through `Identity` nodes). `None` when the ids reach no such table (a graph that
/// uses them otherwise has no table to overrun).
///
/// # Errors
///
/// The file cannot be read or is not an ONNX model, in words.
pub fn token_table(path: &Path, input_ids: &str) -> Result<Option<(String, u64)>, String> {
    let bytes = std::fs::read(path).map_err(|e| e.to_string())?;
    let model =
        ModelProto::decode(bytes.as_slice()).map_err(|e| format!("not an ONNX model ({e})"))?;
    let Some(graph) = model.graph else {
        return Ok(None);
    };
    Ok(table_of(&graph, input_ids))
}

fn table_of(graph: &GraphProto, input_ids: &str) -> Option<(String, u64)> {
    // Tables by name: the initializers of rank 2, and what `Identity` nodes call them.
    let mut rows: BTreeMap<&str, u64> = graph
        .initializer
        .iter()
        .filter(|t| t.dims.len() == 2)
        .filter_map(|t| Some((t.name.as_str(), u64::try_from(t.dims[0]).ok()?)))
        .collect();
    let mut ids: BTreeSet<&str> = BTreeSet::from([input_ids]);
    // Nodes are stored in topological order (an ONNX rule), so one pass follows every path.
    for node in &graph.node {
        let first = node.input.first().map(String::as_str);
        match node.op_type.as_str() {
            "Gather" => {
                if let (Some(table), Some(index)) = (first, node.input.get(1))
                    && ids.contains(index.as_str())
                    && let Some(&n) = rows.get(table)
                {
                    return Some((table.to_string(), n));
                }
            }
            op => {
                if let Some(input) = first {
                    if PASS_IDS.contains(&op) && ids.contains(input) {
                        ids.extend(node.output.iter().map(String::as_str));
                    }
                    if op == "Identity"
                        && let Some(&n) = rows.get(input)
                        && let Some(out) = node.output.first()
                    {
                        rows.insert(out.as_str(), n);
                    }
                }
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(op: &str, input: &[&str], output: &str) -> NodeProto {
        NodeProto {
            input: input.iter().map(|s| s.to_string()).collect(),
            output: vec![output.into()],
            op_type: op.into(),
        }
    }

    #[test]
    fn the_table_is_found_through_casts_and_identities() {
        let graph = GraphProto {
            node: vec![
                node("Identity", &["weights"], "table"),
                node("Cast", &["input_ids"], "ids32"),
                node("Gather", &["table", "ids32"], "embedded"),
            ],
            initializer: vec![TensorProto {
                dims: vec![538, 64],
                name: "weights".into(),
            }],
        };
        assert_eq!(
            table_of(&graph, "input_ids"),
            Some(("table".to_string(), 538))
        );
        assert_eq!(table_of(&graph, "other_input"), None);
    }

    #[test]
    fn the_bundled_text_encoder_has_a_table_for_its_tokenizer() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/roomclip/text.onnx");
        let (_, rows) = token_table(&path, "input_ids").unwrap().expect("a table");
        assert!(rows >= 538, "{rows}");
    }
}
