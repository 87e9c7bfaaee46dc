//! The LLM baselines' protocol against a scripted OpenAI-compatible server on 127.0.0.1: the
//! request they send, and what they make of a good answer, a malformed one, a slow server, an
//! error status, a body that is no chat completion, and a closed port.

#![allow(clippy::unwrap_used)]

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpListener;
use std::thread::{self, JoinHandle};
use std::time::Duration;

use agent::baselines::llm::{Candidate, LlmBaselines, LlmConfig, LlmError, LlmOutcome};
use agent::chat::ChatError;
use agent::conformal::Decision;
use base64::Engine;
use serde_json::{Value, json};

/// One scripted reply.
struct Reply {
    status: u16,
    body: String,
    delay: Duration,
}

/// What the server received.
#[derive(Debug)]
struct Received {
    request_line: String,
    content_type: String,
    body: Value,
}

fn completion(text: &str) -> String {
    json!({
        "id": "chatcmpl-1",
        "object": "chat.completion",
        "choices": [{"index": 0, "message": {"role": "assistant", "content": text}, "finish_reason": "stop"}]
    })
    .to_string()
}

fn ok(text: &str) -> Reply {
    Reply {
        status: 200,
        body: completion(text),
        delay: Duration::ZERO,
    }
}

/// Serves one connection per reply, in order, then stops; returns the base URL and the requests.
fn serve(replies: Vec<Reply>) -> (String, JoinHandle<Vec<Received>>) {
    let listener = TcpListener::bind("127.0.0.1:0").expect("bind a loopback port");
    let url = format!("http://{}", listener.local_addr().expect("local address"));
    let handle = thread::spawn(move || {
        let mut received = Vec::new();
        for reply in replies {
            let (stream, _) = listener.accept().expect("accept");
            stream
                .set_read_timeout(Some(Duration::from_secs(10)))
                .expect("read timeout");
            let mut reader = BufReader::new(stream);
            let mut request_line = String::new();
            reader.read_line(&mut request_line).expect("request line");
            let mut length = 0usize;
            let mut content_type = String::new();
            loop {
                let mut line = String::new();
                reader.read_line(&mut line).expect("header line");
                let line = line.trim_end();
                if line.is_empty() {
                    break;
                }
                let (name, value) = line.split_once(':').expect("a header");
                match name.to_ascii_lowercase().as_str() {
                    "content-length" => length = value.trim().parse().expect("a length"),
                    "content-type" => content_type = value.trim().to_string(),
                    _ => {}
                }
            }
            let mut body = vec![0u8; length];
            reader.read_exact(&mut body).expect("request body");
            received.push(Received {
                request_line: request_line.trim_end().to_string(),
                content_type,
                body: serde_json::from_slice(&body).expect("the request body is JSON"),
            });
            thread::sleep(reply.delay);
            let mut stream = reader.into_inner();
            let response = format!(
                "HTTP/1.1 {} Scripted\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{}",
                reply.status,
                reply.body.len(),
                reply.body
            );
            // A client that timed out has gone; a failed write is then expected.
            let _ = stream.write_all(response.as_bytes());
        }
        received
    });
    (url, handle)
}

fn baselines(url: &str, timeout_secs: f64) -> LlmBaselines {
    LlmBaselines::from_config(&LlmConfig {
        base_url: Some(url.to_string()),
        model: "llava-test".into(),
        timeout_secs,
        ..LlmConfig::default()
    })
    .expect("a valid configuration")
}

fn rooms() -> Vec<Candidate> {
    vec![
        Candidate {
            image_png: Some(b"\x89PNG\r\n\x1a\nroom-a".to_vec()),
            caption: None,
        },
        Candidate {
            image_png: Some(b"\x89PNG\r\n\x1a\nroom-b".to_vec()),
            caption: None,
        },
        Candidate {
            image_png: Some(b"\x89PNG\r\n\x1a\nroom-c".to_vec()),
            caption: Some("the room at the end of the corridor".into()),
        },
    ]
}

#[test]
fn prompt_set_sends_the_rooms_and_reads_the_set() {
    let (url, server) = serve(vec![ok("Looking at the views.\nPrediction set: [B, C]")]);
    let outcome = baselines(&url, 10.0)
        .prompt_set("take me to where I sleep", &rooms())
        .unwrap();
    let LlmOutcome::Decided { decision, answer } = outcome else {
        panic!("the baseline ran");
    };
    assert_eq!(decision, Decision::Ask(vec![1, 2]));
    assert!(answer.contains("Prediction set"));

    let received = server.join().unwrap();
    assert_eq!(received.len(), 1);
    let req = &received[0];
    assert_eq!(req.request_line, "POST /v1/chat/completions HTTP/1.1");
    assert_eq!(req.content_type, "application/json");
    assert_eq!(req.body["model"], "llava-test");
    assert_eq!(req.body["temperature"], 0.0);
    let parts = req.body["messages"][1]["content"].as_array().unwrap();
    let images: Vec<Vec<u8>> = parts
        .iter()
        .filter(|p| p["type"] == "image_url")
        .map(|p| {
            let url = p["image_url"]["url"].as_str().unwrap();
            let data = url.strip_prefix("data:image/png;base64,").unwrap();
            base64::engine::general_purpose::STANDARD
                .decode(data)
                .unwrap()
        })
        .collect();
    assert_eq!(
        images,
        rooms()
            .into_iter()
            .map(|c| c.image_png.unwrap())
            .collect::<Vec<_>>()
    );
    let texts: Vec<&str> = parts.iter().filter_map(|p| p["text"].as_str()).collect();
    assert!(texts[0].contains("take me to where I sleep"));
    assert!(texts.contains(&"Room A:"));
    assert!(texts.contains(&"Room C: the room at the end of the corridor"));
}

#[test]
fn prompt_set_single_and_empty_answers() {
    let (url, server) = serve(vec![ok("Prediction set: [A]"), ok("Prediction set: []")]);
    let b = baselines(&url, 10.0);
    let first = b.prompt_set("the kitchen", &rooms()).unwrap();
    assert!(matches!(
        first,
        LlmOutcome::Decided {
            decision: Decision::Single(0),
            ..
        }
    ));
    let second = b.prompt_set("the kitchen", &rooms()).unwrap();
    assert!(matches!(
        second,
        LlmOutcome::Decided {
            decision: Decision::AskOpen,
            ..
        }
    ));
    server.join().unwrap();
}

#[test]
fn binary_set_certain_and_uncertain() {
    let (url, server) = serve(vec![
        ok("Certain/Uncertain: Certain"),
        ok("Certain/Uncertain: Uncertain"),
    ]);
    let b = baselines(&url, 10.0);
    let certain = b.binary_set("the bathroom", &rooms(), 2).unwrap();
    assert!(matches!(
        certain,
        LlmOutcome::Decided {
            decision: Decision::Single(2),
            ..
        }
    ));
    let uncertain = b.binary_set("the bathroom", &rooms(), 2).unwrap();
    assert!(matches!(
        uncertain,
        LlmOutcome::Decided { decision: Decision::Ask(ref all), .. } if all == &vec![2, 0, 1]
    ));
    let received = server.join().unwrap();
    let last = received[0].body["messages"][1]["content"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|p| p["text"].as_str())
        .next_back()
        .unwrap()
        .to_string();
    assert!(last.contains("room C"), "{last}");
}

#[test]
fn malformed_answers_are_errors() {
    let (url, server) = serve(vec![
        ok("I think it is room B."),
        ok("Prediction set: [B, Q]"),
        ok("Certain/Uncertain: probably"),
    ]);
    let b = baselines(&url, 10.0);
    assert!(matches!(
        b.prompt_set("x", &rooms()),
        Err(LlmError::MalformedAnswer { .. })
    ));
    assert!(matches!(
        b.prompt_set("x", &rooms()),
        Err(LlmError::MalformedAnswer { .. })
    ));
    assert!(matches!(
        b.binary_set("x", &rooms(), 0),
        Err(LlmError::MalformedAnswer { .. })
    ));
    server.join().unwrap();
}

#[test]
fn a_slow_server_times_out() {
    let (url, server) = serve(vec![Reply {
        status: 200,
        body: completion("Prediction set: [A]"),
        delay: Duration::from_millis(1500),
    }]);
    let err = baselines(&url, 0.3).prompt_set("x", &rooms()).unwrap_err();
    assert!(
        matches!(err, LlmError::Chat(ChatError::Timeout { .. })),
        "{err}"
    );
    assert!(err.to_string().contains("0.3 s"), "{err}");
    server.join().unwrap();
}

#[test]
fn server_errors_and_bad_bodies_are_reported() {
    let (url, server) = serve(vec![
        Reply {
            status: 500,
            body: r#"{"error":{"message":"model failed to load"}}"#.into(),
            delay: Duration::ZERO,
        },
        Reply {
            status: 200,
            body: r#"{"object":"list","data":[]}"#.into(),
            delay: Duration::ZERO,
        },
    ]);
    let b = baselines(&url, 10.0);
    let err = b.prompt_set("x", &rooms()).unwrap_err();
    match &err {
        LlmError::Chat(ChatError::Status { status, body, .. }) => {
            assert_eq!(*status, 500);
            assert!(body.contains("model failed to load"));
        }
        other => panic!("expected a status error, got {other}"),
    }
    assert!(matches!(
        b.prompt_set("x", &rooms()),
        Err(LlmError::Chat(ChatError::BadResponse { .. }))
    ));
    server.join().unwrap();
}

#[test]
fn a_closed_port_is_a_transport_error() {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("http://{}", listener.local_addr().unwrap());
    drop(listener);
    let err = baselines(&url, 5.0).prompt_set("x", &rooms()).unwrap_err();
    assert!(
        matches!(err, LlmError::Chat(ChatError::Transport { .. })),
        "{err}"
    );
}
