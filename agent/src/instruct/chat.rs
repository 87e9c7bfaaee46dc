//! An instruction parser backed by a local OpenAI-compatible chat server (llama.cpp's server,
//! vLLM, Ollama's `/v1` endpoint): the paper's LLM inference module with a real LLM.

use serde::{Deserialize, Serialize};

use super::{InstructError, InstructionParser};
use crate::chat::{ChatClient, ChatError, ChatMessage, ChatOptions, OpenAiChatClient, Role};

/// Where the chat server is and how to ask it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChatConfig {
    /// The API base URL, up to and including `/v1`. Plain HTTP only (a local server). Default
    /// `http://127.0.0.1:8080/v1`.
    pub base_url: String,
    /// The model name sent in each request. Default `local`.
    pub model: String,
    /// The whole-request timeout, seconds. Default 30.
    pub timeout_s: f64,
    /// The connect timeout, seconds (capped by `timeout_s`). Default 5.
    pub connect_timeout_s: f64,
    /// The limit on each wait for more bytes, seconds (capped by `timeout_s`). Default 30.
    pub read_timeout_s: f64,
    /// Largest response body read, bytes. Default 1 MiB.
    pub max_response_bytes: u64,
    /// The system prompt. Default [`ChatConfig::DEFAULT_PROMPT`].
    pub system_prompt: String,
}

impl ChatConfig {
    /// The prompt that asks for the room phrase only.
    pub const DEFAULT_PROMPT: &'static str = "You turn a wheelchair user's request into a \
        description of the room they want to go to. Answer with the room description only, as a \
        short noun phrase, keeping every detail the user gave about the room (its type, objects, \
        colours, materials, sizes and neighbouring rooms) and nothing else.";
}

impl Default for ChatConfig {
    fn default() -> Self {
        ChatConfig {
            base_url: "http://127.0.0.1:8080/v1".to_string(),
            model: "local".to_string(),
            timeout_s: 30.0,
            connect_timeout_s: 5.0,
            read_timeout_s: 30.0,
            max_response_bytes: 1 << 20,
            system_prompt: ChatConfig::DEFAULT_PROMPT.to_string(),
        }
    }
}

/// Asks a chat server for the room description; temperature 0 for repeatable answers.
#[derive(Debug)]
pub struct ChatParser {
    system_prompt: String,
    client: OpenAiChatClient,
}

impl ChatParser {
    /// A parser for the server in `config`.
    ///
    /// # Errors
    ///
    /// [`ChatError::Config`] for a URL that is not plain HTTP or a limit that is not positive.
    pub fn new(config: ChatConfig) -> Result<ChatParser, ChatError> {
        let url = format!("{}/chat/completions", config.base_url.trim_end_matches('/'));
        let options = ChatOptions {
            model: config.model,
            max_tokens: 96,
            temperature: 0.0,
            timeout_s: config.timeout_s,
            connect_timeout_s: config.connect_timeout_s.min(config.timeout_s),
            read_timeout_s: config.read_timeout_s.min(config.timeout_s),
            max_response_bytes: config.max_response_bytes,
        };
        Ok(ChatParser {
            system_prompt: config.system_prompt,
            client: OpenAiChatClient::new(url, options)?,
        })
    }
}

impl InstructionParser for ChatParser {
    fn room_description(&self, instruction: &str) -> Result<String, InstructError> {
        let content = self.client.complete(&[
            ChatMessage::text(Role::System, self.system_prompt.as_str()),
            ChatMessage::text(Role::User, instruction),
        ])?;
        // Models often wrap the phrase in quotes or end it with a full stop.
        let d = content
            .trim()
            .trim_matches(|c: char| c == '"' || c == '\'' || c == '.' || c.is_whitespace())
            .to_lowercase();
        if d.is_empty() {
            return Err(InstructError::Empty {
                instruction: instruction.to_string(),
            });
        }
        Ok(d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;
    use std::net::TcpListener;

    /// A scripted server: answers each connection with the next canned (status, body) and
    /// hands back the request bodies it saw.
    fn serve(answers: Vec<(u16, String)>) -> (String, std::thread::JoinHandle<Vec<String>>) {
        let listener = TcpListener::bind("127.0.0.1:0").expect("bind loopback");
        let addr = listener.local_addr().expect("address");
        let handle = std::thread::spawn(move || {
            let mut seen = Vec::new();
            for (status, body) in answers {
                let (stream, _) = listener.accept().expect("accept");
                let (request_line, request_body) = crate::chat::test_http::read_request(&stream);
                seen.push(format!("{request_line}{request_body}"));
                let mut stream = stream;
                write!(
                    stream,
                    "HTTP/1.1 {status} X\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
                    body.len()
                )
                .expect("write");
            }
            seen
        });
        (format!("http://{addr}/v1"), handle)
    }

    #[test]
    fn asks_the_server_and_cleans_the_answer() {
        let answer = r#"{"choices":[{"message":{"role":"assistant","content":" \"The bedroom with the green armchair.\" "}}]}"#;
        let (url, handle) = serve(vec![(200, answer.to_string()), (500, "boom".to_string())]);
        let p = ChatParser::new(ChatConfig {
            base_url: url,
            model: "tiny".to_string(),
            ..ChatConfig::default()
        })
        .expect("valid parser");
        let d = p
            .room_description("Could you take me to the bedroom with the green armchair?")
            .expect("answer");
        assert_eq!(d, "the bedroom with the green armchair");
        let err = p.room_description("take me to the kitchen").unwrap_err();
        assert!(
            matches!(
                &err,
                InstructError::Chat(ChatError::Status { status: 500, .. })
            ),
            "{err}"
        );
        let seen = handle.join().expect("server");
        assert!(
            seen[0].starts_with("POST /v1/chat/completions"),
            "{}",
            seen[0]
        );
        let body: serde_json::Value = serde_json::from_str(
            seen[0]
                .split_once('{')
                .map(|(_, b)| b)
                .map(|b| format!("{{{b}"))
                .as_deref()
                .unwrap_or("{}"),
        )
        .expect("json body");
        assert_eq!(body["model"], "tiny");
        assert_eq!(
            body["messages"][1]["content"],
            "Could you take me to the bedroom with the green armchair?"
        );
    }

    #[test]
    fn unreachable_server_is_an_error() {
        // Bind and drop to get a loopback port that nothing listens on.
        let port = TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .expect("port")
            .port();
        let p = ChatParser::new(ChatConfig {
            base_url: format!("http://127.0.0.1:{port}/v1"),
            timeout_s: 2.0,
            ..ChatConfig::default()
        })
        .expect("valid parser");
        assert!(matches!(
            p.room_description("take me home"),
            Err(InstructError::Chat(ChatError::Transport { .. }))
        ));
    }
}
