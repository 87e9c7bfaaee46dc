//! The one chat-completions client: `POST .../chat/completions` of an OpenAI-compatible server
//! (llama.cpp's `llama-server`, vLLM, ollama's `/v1`) over plain HTTP, bounded in time and size.
//!
//! Every request has a connect timeout, a per-read timeout (a server that stops sending is cut
//! off after it, not after the whole-request limit), a whole-request timeout and a cap on the
//! response body, so that a stalled, broken or hostile server costs at most a known time and
//! memory. Each failure is its own [`ChatError`] variant with the endpoint in its message. The
//! instruction parser ([`crate::instruct::ChatParser`]) and the multimodal baselines
//! ([`crate::baselines::llm`]) both talk through it.

use std::time::Duration;

use base64::Engine;
use serde_json::{Value, json};
use thiserror::Error;

/// Who speaks a message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Instructions to the model.
    System,
    /// The question.
    User,
}

/// One part of a message's content.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ContentPart {
    /// Text.
    Text(String),
    /// A PNG image (the bytes of the file).
    PngImage(Vec<u8>),
}

/// One chat message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChatMessage {
    /// The speaker.
    pub role: Role,
    /// The content, in order.
    pub parts: Vec<ContentPart>,
}

impl ChatMessage {
    /// A message of one text part.
    pub fn text(role: Role, text: impl Into<String>) -> ChatMessage {
        ChatMessage {
            role,
            parts: vec![ContentPart::Text(text.into())],
        }
    }
}

/// How a request is sent and how far it may go.
#[derive(Debug, Clone, PartialEq)]
pub struct ChatOptions {
    /// The model name sent with each request.
    pub model: String,
    /// Most tokens the answer may have.
    pub max_tokens: u32,
    /// Sampling temperature (0: the most likely answer, repeatable).
    pub temperature: f64,
    /// Limit on a whole request, connection to last byte, seconds. Default 120.
    pub timeout_s: f64,
    /// Limit on opening the connection, seconds. Default 5 (the server is local).
    pub connect_timeout_s: f64,
    /// Limit on each wait for more bytes from the server, seconds: a server that stalls is cut
    /// off after this long. Default 60 (a CPU model may think that long before its first byte).
    pub read_timeout_s: f64,
    /// Largest response body read, bytes; a longer one is an error. Default 4 MiB (an answer
    /// is a few lines of JSON).
    pub max_response_bytes: u64,
}

impl Default for ChatOptions {
    fn default() -> Self {
        ChatOptions {
            model: "local".into(),
            max_tokens: 64,
            temperature: 0.0,
            timeout_s: 120.0,
            connect_timeout_s: 5.0,
            read_timeout_s: 60.0,
            max_response_bytes: 4 << 20,
        }
    }
}

/// Why a chat request failed.
#[derive(Debug, Error)]
pub enum ChatError {
    /// The configuration cannot be used.
    #[error("chat client configuration: {0}")]
    Config(String),
    /// A time limit ran out.
    #[error("{url}: {phase} took longer than {timeout_s} s")]
    Timeout {
        /// The endpoint.
        url: String,
        /// What was going on: connecting, waiting for bytes, the whole request.
        phase: &'static str,
        /// The limit that ran out, seconds.
        timeout_s: f64,
    },
    /// The connection or transfer failed, or the server does not speak HTTP.
    #[error("{url}: {what}")]
    Transport {
        /// The endpoint.
        url: String,
        /// What failed, in words.
        what: &'static str,
        /// The HTTP client's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// The server answered with an HTTP error status.
    #[error("{url}: HTTP status {status}: {body}")]
    Status {
        /// The endpoint.
        url: String,
        /// The status code.
        status: u16,
        /// The start of the response body.
        body: String,
    },
    /// The response body is larger than the cap.
    #[error("{url}: the response is larger than the {limit_bytes}-byte limit")]
    TooLarge {
        /// The endpoint.
        url: String,
        /// The cap, bytes.
        limit_bytes: u64,
    },
    /// The response is not a chat completion.
    #[error("{url}: not a chat completion: {reason}")]
    BadResponse {
        /// The endpoint.
        url: String,
        /// What is wrong with it.
        reason: String,
    },
}

/// A chat model: messages in, the assistant's text out. Clients are shared across the worker
/// threads of an experiment, hence `Send + Sync`.
pub trait ChatClient: Send + Sync {
    /// Sends the conversation and returns the answer's text.
    fn complete(&self, messages: &[ChatMessage]) -> Result<String, ChatError>;
}

/// A [`ChatClient`] for one chat-completions endpoint over plain HTTP.
#[derive(Debug)]
pub struct OpenAiChatClient {
    agent: ureq::Agent,
    url: String,
    options: ChatOptions,
}

fn positive(name: &str, v: f64) -> Result<Duration, ChatError> {
    if v.is_finite() && v > 0.0 {
        Ok(Duration::from_secs_f64(v))
    } else {
        Err(ChatError::Config(format!(
            "{name} must be a positive number of seconds, got {v}"
        )))
    }
}

impl OpenAiChatClient {
    /// A client for the endpoint `url` (the full `http://.../chat/completions` address).
    ///
    /// # Errors
    ///
    /// [`ChatError::Config`] for a URL that is not plain `http://` or a limit that is not
    /// positive.
    pub fn new(url: impl Into<String>, options: ChatOptions) -> Result<Self, ChatError> {
        let url = url.into();
        if !url.starts_with("http://") {
            return Err(ChatError::Config(format!(
                "the chat server's URL must be a plain http:// URL of a local server, got {url:?}"
            )));
        }
        let global = positive("the request timeout", options.timeout_s)?;
        let connect = positive("the connect timeout", options.connect_timeout_s)?;
        let read = positive("the read timeout", options.read_timeout_s)?;
        if options.max_response_bytes == 0 {
            return Err(ChatError::Config(
                "the response size limit must be at least 1 byte".into(),
            ));
        }
        let agent_config = ureq::Agent::config_builder()
            .timeout_global(Some(global))
            .timeout_connect(Some(connect))
            .timeout_per_read(Some(read))
            // Error statuses are read as data so that their body reaches the message.
            .http_status_as_error(false)
            // The server is local: a proxy from the environment must not intercept it.
            .proxy(None)
            .build();
        Ok(OpenAiChatClient {
            agent: agent_config.into(),
            url,
            options,
        })
    }

    /// The endpoint requests go to.
    pub fn url(&self) -> &str {
        &self.url
    }

    /// The options the client was made with.
    pub fn options(&self) -> &ChatOptions {
        &self.options
    }

    fn transport_error(&self, err: ureq::Error) -> ChatError {
        let timeout = |phase, timeout_s| ChatError::Timeout {
            url: self.url.clone(),
            phase,
            timeout_s,
        };
        let o = &self.options;
        match err {
            ureq::Error::Timeout(ureq::Timeout::Connect | ureq::Timeout::Resolve) => {
                timeout("connecting", o.connect_timeout_s)
            }
            ureq::Error::Timeout(ureq::Timeout::PerRead) => {
                timeout("waiting for the server's next bytes", o.read_timeout_s)
            }
            ureq::Error::Timeout(_) => timeout("the whole request", o.timeout_s),
            ureq::Error::Io(e) if e.kind() == std::io::ErrorKind::TimedOut => {
                timeout("waiting for the server's next bytes", o.read_timeout_s)
            }
            ureq::Error::BodyExceedsLimit(limit_bytes) => ChatError::TooLarge {
                url: self.url.clone(),
                limit_bytes,
            },
            ureq::Error::LargeResponseHeader(..) => ChatError::BadResponse {
                url: self.url.clone(),
                reason: "the response headers are too large".into(),
            },
            ureq::Error::Io(e) if e.kind() == std::io::ErrorKind::ConnectionRefused => {
                ChatError::Transport {
                    url: self.url.clone(),
                    what: "no server answers (is it running?)",
                    source: Box::new(e),
                }
            }
            ureq::Error::Protocol(e) => ChatError::Transport {
                url: self.url.clone(),
                what: "the server did not answer in HTTP",
                source: Box::new(e),
            },
            other => ChatError::Transport {
                url: self.url.clone(),
                what: "the request failed",
                source: Box::new(other),
            },
        }
    }
}

/// Checks that something listens at the host and port of the plain `http://` URL `url`, by
/// opening (and closing) one connection within `timeout_s`: a run refuses, before any work, a
/// server that is not there, instead of failing on every instruction.
///
/// # Errors
///
/// [`ChatError::Config`] for a URL that is not plain `http://` or names no host,
/// [`ChatError::Timeout`] when connecting takes longer, [`ChatError::Transport`] when the
/// connection is refused or the host is not found.
pub fn probe(url: &str, timeout_s: f64) -> Result<(), ChatError> {
    use std::net::ToSocketAddrs;
    let rest = url
        .strip_prefix("http://")
        .ok_or_else(|| ChatError::Config(format!("{url:?} is not a plain http:// URL")))?;
    let authority = rest.split(['/', '?', '#']).next().unwrap_or_default();
    // `user@host:port` is allowed by URLs; the user part plays no role in connecting.
    let host_port = authority.rsplit('@').next().unwrap_or_default();
    if host_port.is_empty() {
        return Err(ChatError::Config(format!("{url:?} names no host")));
    }
    let with_port = if host_port
        .rsplit_once(':')
        .is_some_and(|(_, p)| !p.contains(']'))
    {
        host_port.to_string()
    } else {
        format!("{host_port}:80")
    };
    let timeout = positive("the connect timeout", timeout_s)?;
    let transport = |what, e: std::io::Error| ChatError::Transport {
        url: url.to_string(),
        what,
        source: Box::new(e),
    };
    let addrs: Vec<std::net::SocketAddr> = with_port
        .to_socket_addrs()
        .map_err(|e| transport("the host is not found", e))?
        .collect();
    let mut last = None;
    for addr in addrs {
        match std::net::TcpStream::connect_timeout(&addr, timeout) {
            Ok(_) => return Ok(()),
            Err(e) => last = Some(e),
        }
    }
    Err(match last {
        Some(e) if e.kind() == std::io::ErrorKind::TimedOut => ChatError::Timeout {
            url: url.to_string(),
            phase: "connecting",
            timeout_s,
        },
        Some(e) => transport("no server answers (is it running?)", e),
        None => transport(
            "the host is not found",
            std::io::Error::new(std::io::ErrorKind::NotFound, "no address"),
        ),
    })
}

/// The JSON body of a chat-completions request. A message of one text part is sent as a plain
/// string, the others as a list of parts (images as `data:` URLs).
pub fn request_body(
    model: &str,
    max_tokens: u32,
    temperature: f64,
    messages: &[ChatMessage],
) -> Value {
    let b64 = base64::engine::general_purpose::STANDARD;
    let messages: Vec<Value> = messages
        .iter()
        .map(|m| {
            let role = match m.role {
                Role::System => "system",
                Role::User => "user",
            };
            if let [ContentPart::Text(t)] = m.parts.as_slice() {
                return json!({"role": role, "content": t});
            }
            let parts: Vec<Value> = m
                .parts
                .iter()
                .map(|p| match p {
                    ContentPart::Text(t) => json!({"type": "text", "text": t}),
                    ContentPart::PngImage(bytes) => json!({
                        "type": "image_url",
                        "image_url": {"url": format!("data:image/png;base64,{}", b64.encode(bytes))}
                    }),
                })
                .collect();
            json!({"role": role, "content": parts})
        })
        .collect();
    json!({
        "model": model,
        "messages": messages,
        "max_tokens": max_tokens,
        "temperature": temperature,
        "stream": false,
    })
}

/// The assistant's text of a chat-completions response body.
///
/// # Errors
///
/// What is wrong with the body, in words.
pub fn response_text(body: &str) -> Result<String, String> {
    let v: Value = serde_json::from_str(body).map_err(|e| format!("not JSON: {e}"))?;
    let content = v
        .get("choices")
        .and_then(|c| c.get(0))
        .and_then(|c| c.get("message"))
        .and_then(|m| m.get("content"))
        .ok_or_else(|| "no choices[0].message.content".to_string())?;
    content
        .as_str()
        .map(str::to_owned)
        .ok_or_else(|| "choices[0].message.content is not a string".to_string())
}

impl ChatClient for OpenAiChatClient {
    fn complete(&self, messages: &[ChatMessage]) -> Result<String, ChatError> {
        let o = &self.options;
        let body = request_body(&o.model, o.max_tokens, o.temperature, messages).to_string();
        let mut response = self
            .agent
            .post(&self.url)
            .header("Content-Type", "application/json")
            .send(body)
            .map_err(|e| self.transport_error(e))?;
        let status = response.status().as_u16();
        let text = response
            .body_mut()
            .with_config()
            .limit(o.max_response_bytes)
            .lossy_utf8(true)
            .read_to_string()
            .map_err(|e| self.transport_error(e))?;
        if !(200..300).contains(&status) {
            return Err(ChatError::Status {
                url: self.url.clone(),
                status,
                body: text.chars().take(300).collect(),
            });
        }
        response_text(&text).map_err(|reason| ChatError::BadResponse {
            url: self.url.clone(),
            reason,
        })
    }
}

/// The request side of the scripted loopback servers that the client's tests (and the
/// instruction parser's) answer with.
#[cfg(test)]
pub(crate) mod test_http {
    use std::io::{BufRead, BufReader, Read};
    use std::net::TcpStream;

    /// Reads one HTTP request from `stream`: its request line (trimmed) and its body.
    pub(crate) fn read_request(stream: &TcpStream) -> (String, String) {
        let mut reader = BufReader::new(stream.try_clone().expect("clone"));
        let mut len = 0usize;
        let mut request_line = String::new();
        reader.read_line(&mut request_line).expect("request line");
        loop {
            let mut line = String::new();
            reader.read_line(&mut line).expect("header");
            if line.trim().is_empty() {
                break;
            }
            if let Some(v) = line.to_ascii_lowercase().strip_prefix("content-length:") {
                len = v.trim().parse().expect("length");
            }
        }
        let mut buf = vec![0u8; len];
        reader.read_exact(&mut buf).expect("body");
        (
            request_line.trim().to_owned(),
            String::from_utf8_lossy(&buf).into_owned(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;
    use std::net::{TcpListener, TcpStream};

    /// What the scripted server does with one connection, after reading its request.
    enum Script {
        /// Answers with this status and body.
        Answer(u16, String),
        /// Sends the start of a response, then nothing for this long.
        Stall(Duration),
        /// Sends bytes that are not HTTP.
        Garbage,
        /// Sends a body of this many bytes.
        Huge(usize),
        /// Sends a body of this many bytes with no length, ended by closing the connection.
        HugeUnsized(usize),
        /// Sends nothing at all for this long.
        Silent(Duration),
        /// Sends a whole answer one byte every this long.
        Trickle(Duration),
    }

    /// Writes `n` spaces in 64 KiB pieces, stopping at the first error.
    fn write_spaces(stream: &mut TcpStream, mut n: usize) -> std::io::Result<()> {
        let chunk = vec![b' '; 64 * 1024];
        while n > 0 {
            let k = n.min(chunk.len());
            stream.write_all(&chunk[..k])?;
            n -= k;
        }
        Ok(())
    }

    fn read_request(stream: &TcpStream) -> String {
        test_http::read_request(stream).1
    }

    /// A server on the loopback address that plays one script per connection and hands back
    /// the request bodies it saw.
    fn serve(scripts: Vec<Script>) -> (String, std::thread::JoinHandle<Vec<String>>) {
        let listener = TcpListener::bind("127.0.0.1:0").expect("bind loopback");
        let addr = listener.local_addr().expect("address");
        let handle = std::thread::spawn(move || {
            let mut seen = Vec::new();
            for script in scripts {
                let (mut stream, _) = listener.accept().expect("accept");
                seen.push(read_request(&stream));
                // The client may hang up first (a cap or a timeout): write errors are expected.
                let _ = match script {
                    Script::Answer(status, body) => write!(
                        stream,
                        "HTTP/1.1 {status} X\r\nContent-Type: application/json\r\n\
                         Content-Length: {}\r\nConnection: close\r\n\r\n{body}",
                        body.len()
                    ),
                    Script::Stall(d) => {
                        let r = stream
                            .write_all(b"HTTP/1.1 200 OK\r\nContent-Length: 100\r\n\r\n{\"cho");
                        std::thread::sleep(d);
                        r
                    }
                    Script::Garbage => stream.write_all(b"\x00\x01 not http at all\r\n\r\n"),
                    Script::Huge(n) => {
                        let head = format!(
                            "HTTP/1.1 200 OK\r\nContent-Length: {n}\r\nConnection: close\r\n\r\n"
                        );
                        stream
                            .write_all(head.as_bytes())
                            .and_then(|()| write_spaces(&mut stream, n))
                    }
                    Script::HugeUnsized(n) => stream
                        .write_all(b"HTTP/1.1 200 OK\r\nConnection: close\r\n\r\n")
                        .and_then(|()| write_spaces(&mut stream, n)),
                    Script::Silent(d) => {
                        std::thread::sleep(d);
                        Ok(())
                    }
                    Script::Trickle(every) => {
                        let ok = r#"{"choices":[{"message":{"content":"the kitchen"}}]}"#;
                        let answer = format!(
                            "HTTP/1.1 200 OK\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{ok}",
                            ok.len()
                        );
                        let mut r = Ok(());
                        for b in answer.bytes() {
                            r = stream.write_all(&[b]).and_then(|()| stream.flush());
                            if r.is_err() {
                                break;
                            }
                            std::thread::sleep(every);
                        }
                        r
                    }
                };
            }
            seen
        });
        (format!("http://{addr}/v1/chat/completions"), handle)
    }

    fn client(url: &str, options: ChatOptions) -> OpenAiChatClient {
        OpenAiChatClient::new(url, options).expect("valid client")
    }

    fn ask(c: &OpenAiChatClient) -> Result<String, ChatError> {
        c.complete(&[ChatMessage::text(Role::User, "where to?")])
    }

    /// The error of one question to a server that follows `script`, how long the question
    /// took, and the server's URL.
    fn failure(script: Script, options: ChatOptions) -> (ChatError, Duration, String) {
        let (url, handle) = serve(vec![script]);
        let c = client(&url, options);
        let started = std::time::Instant::now();
        let err = ask(&c).unwrap_err();
        let took = started.elapsed();
        handle.join().expect("server");
        (err, took, url)
    }

    #[test]
    fn answers_are_read_and_text_messages_are_plain_strings() {
        let ok = r#"{"choices":[{"message":{"role":"assistant","content":"the kitchen"}}]}"#;
        let (url, handle) = serve(vec![Script::Answer(200, ok.into())]);
        let c = client(&url, ChatOptions::default());
        assert_eq!(ask(&c).expect("answer"), "the kitchen");
        let seen = handle.join().expect("server");
        let body: Value = serde_json::from_str(&seen[0]).expect("json body");
        assert_eq!(body["messages"][0]["content"], "where to?");
        assert_eq!(body["model"], "local");
    }

    #[test]
    fn a_stalled_server_is_cut_off_by_the_read_timeout() {
        let (err, took, _) = failure(
            Script::Stall(Duration::from_secs(5)),
            ChatOptions {
                read_timeout_s: 0.3,
                timeout_s: 30.0,
                ..ChatOptions::default()
            },
        );
        assert!(matches!(err, ChatError::Timeout { .. }), "{err}");
        assert!(err.to_string().contains("0.3 s"), "{err}");
        // Cut off by the read limit, well before the whole-request limit or the stall's end.
        assert!(took < Duration::from_secs(4));
    }

    #[test]
    fn garbage_is_not_http() {
        let (url, handle) = serve(vec![Script::Garbage]);
        let err = ask(&client(&url, ChatOptions::default())).unwrap_err();
        assert!(matches!(err, ChatError::Transport { .. }), "{err}");
        assert!(err.to_string().contains(&url), "{err}");
        handle.join().expect("server");
    }

    #[test]
    fn a_huge_body_is_refused_at_the_cap() {
        let (err, _, _) = failure(
            Script::Huge(3 << 20),
            ChatOptions {
                max_response_bytes: 1 << 20,
                ..ChatOptions::default()
            },
        );
        assert!(
            matches!(err, ChatError::TooLarge { limit_bytes, .. } if limit_bytes == 1 << 20),
            "{err}"
        );
        assert!(err.to_string().contains("1048576-byte limit"), "{err}");
    }

    #[test]
    fn a_server_that_sends_nothing_is_cut_off_by_the_read_timeout() {
        let (err, took, url) = failure(
            Script::Silent(Duration::from_secs(5)),
            ChatOptions {
                read_timeout_s: 0.3,
                ..ChatOptions::default()
            },
        );
        assert!(
            matches!(err, ChatError::Timeout { timeout_s, .. } if timeout_s == 0.3),
            "{err}"
        );
        assert!(err.to_string().contains(&url), "{err}");
        assert!(took < Duration::from_secs(4));
    }

    #[test]
    fn a_server_that_trickles_is_cut_off_by_the_whole_request_timeout() {
        // Every byte comes well within the read timeout; the answer as a whole would take
        // over 10 s.
        let (err, took, _) = failure(
            Script::Trickle(Duration::from_millis(80)),
            ChatOptions {
                timeout_s: 1.0,
                read_timeout_s: 30.0,
                ..ChatOptions::default()
            },
        );
        assert!(
            matches!(&err, ChatError::Timeout { phase: "the whole request", timeout_s, .. } if *timeout_s == 1.0),
            "{err}"
        );
        assert!(took < Duration::from_secs(5));
    }

    #[test]
    fn a_huge_body_without_a_length_is_refused_at_the_cap() {
        let (err, _, _) = failure(
            Script::HugeUnsized(3 << 20),
            ChatOptions {
                max_response_bytes: 1 << 20,
                ..ChatOptions::default()
            },
        );
        assert!(matches!(err, ChatError::TooLarge { .. }), "{err}");
    }

    #[test]
    fn no_server_is_named_as_such() {
        // A port that was free a moment ago: nothing listens on it.
        let port = TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .expect("a free port")
            .port();
        let url = format!("http://127.0.0.1:{port}/v1/chat/completions");
        let err = ask(&client(&url, ChatOptions::default())).unwrap_err();
        assert!(matches!(err, ChatError::Transport { .. }), "{err}");
        assert!(
            err.to_string()
                .contains(&format!("{url}: no server answers (is it running?)")),
            "{err}"
        );
    }

    #[test]
    fn error_statuses_and_non_completions_are_named() {
        let (url, handle) = serve(vec![
            Script::Answer(503, "busy".into()),
            Script::Answer(200, "{\"id\": 1}".into()),
        ]);
        let c = client(&url, ChatOptions::default());
        let err = ask(&c).unwrap_err();
        assert!(
            matches!(&err, ChatError::Status { status: 503, body, .. } if body == "busy"),
            "{err}"
        );
        let err = ask(&c).unwrap_err();
        assert!(matches!(err, ChatError::BadResponse { .. }), "{err}");
        handle.join().expect("server");
    }

    #[test]
    fn unusable_configurations_are_refused() {
        let url = "http://127.0.0.1:1/v1/chat/completions";
        for options in [
            ChatOptions {
                read_timeout_s: 0.0,
                ..ChatOptions::default()
            },
            ChatOptions {
                connect_timeout_s: f64::NAN,
                ..ChatOptions::default()
            },
            ChatOptions {
                max_response_bytes: 0,
                ..ChatOptions::default()
            },
        ] {
            assert!(matches!(
                OpenAiChatClient::new(url, options),
                Err(ChatError::Config(_))
            ));
        }
        assert!(matches!(
            OpenAiChatClient::new("https://example.invalid/v1", ChatOptions::default()),
            Err(ChatError::Config(_))
        ));
    }
}
