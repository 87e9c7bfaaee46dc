//! Prompt Set and Binary Set: the paper's multimodal-LLM baselines, against an
//! OpenAI-compatible chat-completions server (llama.cpp's `llama-server` or ollama serving a
//! LLaVA model on the local machine).
//!
//! The rooms of the floor are shown as top-down views labelled with letters (A, B, ..., Z, AA,
//! AB, ...: floors can have more than 26 rooms). *Prompt Set* asks for every room the person
//! could mean and expects one line `Prediction set: [B, D]`; *Binary Set* names the room the
//! robot would pick and expects `Certain/Uncertain: Certain` or `Certain/Uncertain: Uncertain`.
//! Answers are parsed strictly: the reply must hold exactly one line that starts with the key
//! (ASCII case ignored; other lines are ignored), and that line must be well formed, or the
//! call fails with [`LlmError::MalformedAnswer`] rather than guessing.
//!
//! When no server is configured the baselines return [`LlmOutcome::NotRun`]: an experiment then
//! reports them as not run instead of inventing numbers.
//!
//! Each request is bounded by the chat client; a run of requests is bounded too: after
//! [`LlmConfig::max_failures_in_a_row`] failed requests in a row (a dead or stalled server), or
//! once the requests have taken [`LlmConfig::budget_s`] in all, the baselines stop asking and
//! fail at once with [`LlmError::Stopped`], so a run against a dead server costs a few
//! timeouts, not one per instruction. A malformed answer is a server that answers: it resets
//! the count. Error texts are kept short ([`STORED_TEXT_CHARS`]): a record keeps the reason, not
//! the server's whole reply.

use std::sync::Mutex;
use std::time::Instant;

use thiserror::Error;

use crate::conformal::{Decision, PredictionSet};
use crate::dialogue::{parse_room_letter, room_letter};

/// Where and how to reach the chat-completions server.
#[derive(Debug, Clone, PartialEq)]
pub struct LlmConfig {
    /// Base URL of the server, without the `/v1/...` path, e.g. `http://127.0.0.1:8080`
    /// (llama.cpp) or `http://127.0.0.1:11434` (ollama). Default `None`: the baselines are not
    /// run.
    pub base_url: Option<String>,
    /// Model name sent with each request. Default `"llava"`.
    pub model: String,
    /// Limit on a whole request, connection to last byte, in seconds. Default 120 (a 7B LLaVA
    /// on a CPU takes tens of seconds for a few images).
    pub timeout_secs: f64,
    /// Limit on opening the connection, seconds. Default 5 (the server is local).
    pub connect_timeout_secs: f64,
    /// Limit on each wait for more bytes, seconds (capped by `timeout_secs`): a server that
    /// stops sending is cut off after it. Default 60.
    pub read_timeout_secs: f64,
    /// Largest response body read, bytes. Default 4 MiB.
    pub max_response_bytes: u64,
    /// Most tokens the answer may have. Default 64 (an answer is one short line).
    pub max_tokens: u32,
    /// Sampling temperature. Default 0 (the most likely answer, repeatable).
    pub temperature: f64,
    /// Failed requests in a row after which no more are sent. Default 5.
    pub max_failures_in_a_row: usize,
    /// The time every request together may take, seconds; none is sent once it is spent.
    /// Default 7200.
    pub budget_s: f64,
}

impl Default for LlmConfig {
    fn default() -> Self {
        Self {
            base_url: None,
            model: "llava".into(),
            timeout_secs: 120.0,
            connect_timeout_secs: 5.0,
            read_timeout_secs: 60.0,
            max_response_bytes: 4 << 20,
            max_tokens: 64,
            temperature: 0.0,
            max_failures_in_a_row: 5,
            budget_s: 7200.0,
        }
    }
}

/// The most characters of a server's text (an answer, a reason) an error keeps.
pub const STORED_TEXT_CHARS: usize = 200;

/// `text` cut to [`STORED_TEXT_CHARS`] characters, saying how long it was when it is cut.
pub fn short_text(text: &str) -> String {
    match text.char_indices().nth(STORED_TEXT_CHARS) {
        None => text.to_string(),
        Some((end, _)) => format!("{}... ({} bytes in all)", &text[..end], text.len()),
    }
}

/// Failures of the LLM baselines.
#[derive(Debug, Error)]
pub enum LlmError {
    /// The configuration cannot be used.
    #[error("LLM configuration: {0}")]
    Config(String),
    /// The chat-completions call failed: the connection, a time limit, an HTTP status, the
    /// size of the answer or its form.
    #[error(transparent)]
    Chat(#[from] ChatError),
    /// The model's answer does not have the required form.
    #[error("malformed answer ({reason}): {answer:?}")]
    MalformedAnswer {
        /// The model's text, cut to [`STORED_TEXT_CHARS`] characters.
        answer: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The request was not sent: the run's requests failed too often in a row, or spent their
    /// time budget.
    #[error("not asked: {0}")]
    Stopped(String),
}

pub use crate::chat::{ChatClient, ChatMessage, ContentPart, Role, request_body, response_text};
use crate::chat::{ChatError, ChatOptions, OpenAiChatClient};

/// Checks, before a run asks it anything, that a server listens at `config.base_url`
/// ([`crate::chat::probe`] with the connect timeout); nothing to check when none is configured.
///
/// # Errors
///
/// The probe's [`ChatError`].
pub fn probe_server(config: &LlmConfig) -> Result<(), LlmError> {
    match &config.base_url {
        Some(base) => Ok(crate::chat::probe(
            base,
            config.connect_timeout_secs.min(config.timeout_secs),
        )?),
        None => Ok(()),
    }
}

/// The client of `config`, or `None` when no base URL is configured.
fn open_client(config: &LlmConfig) -> Result<Option<OpenAiChatClient>, LlmError> {
    let Some(base) = &config.base_url else {
        return Ok(None);
    };
    if !base.starts_with("http://") {
        return Err(LlmError::Config(format!(
            "base_url must be a plain http:// URL of a local server, got {base:?}"
        )));
    }
    if !(config.timeout_secs.is_finite() && config.timeout_secs > 0.0) {
        return Err(LlmError::Config(format!(
            "timeout_secs must be positive, got {}",
            config.timeout_secs
        )));
    }
    let options = ChatOptions {
        model: config.model.clone(),
        max_tokens: config.max_tokens,
        temperature: config.temperature,
        timeout_s: config.timeout_secs,
        connect_timeout_s: config.connect_timeout_secs.min(config.timeout_secs),
        read_timeout_s: config.read_timeout_secs.min(config.timeout_secs),
        max_response_bytes: config.max_response_bytes,
    };
    let url = format!("{}/v1/chat/completions", base.trim_end_matches('/'));
    Ok(Some(OpenAiChatClient::new(url, options)?))
}

/// A room as shown to the model.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Candidate {
    /// The room's top-down view as PNG bytes, if there is one.
    pub image_png: Option<Vec<u8>>,
    /// Optional text shown with it (never the room's type, which would give the answer away).
    pub caption: Option<String>,
}

const SYSTEM_PROMPT: &str = "You help a robotic wheelchair find the room a person wants to go \
to. You see top-down views of the rooms of one floor, each labelled with a letter.";

fn room_parts(candidates: &[Candidate]) -> Vec<ContentPart> {
    let mut parts = Vec::new();
    for (i, c) in candidates.iter().enumerate() {
        let mut text = format!("Room {}:", room_letter(i));
        if let Some(caption) = &c.caption {
            text.push(' ');
            text.push_str(caption);
        }
        parts.push(ContentPart::Text(text));
        if let Some(png) = &c.image_png {
            parts.push(ContentPart::PngImage(png.clone()));
        }
    }
    parts
}

/// The system prompt, then the person's `instruction`, the rooms `candidates` and `question`
/// as the user's turn: the conversation both LLM baselines send.
fn conversation(instruction: &str, candidates: &[Candidate], question: String) -> Vec<ChatMessage> {
    let mut parts = vec![ContentPart::Text(format!(
        "The person said: \"{instruction}\"\nThe rooms are:"
    ))];
    parts.extend(room_parts(candidates));
    parts.push(ContentPart::Text(question));
    vec![
        ChatMessage {
            role: Role::System,
            parts: vec![ContentPart::Text(SYSTEM_PROMPT.into())],
        },
        ChatMessage {
            role: Role::User,
            parts,
        },
    ]
}

/// The Prompt Set conversation for `instruction` over the rooms `candidates`.
pub fn prompt_set_messages(instruction: &str, candidates: &[Candidate]) -> Vec<ChatMessage> {
    conversation(
        instruction,
        candidates,
        "Which rooms could the person mean? List every room that could be the one they mean \
         and no other. Answer with one line in exactly this form, with the letters of the \
         rooms: Prediction set: [A, C]"
            .into(),
    )
}

/// The Binary Set conversation: is the model certain that `proposed` is the room meant?
pub fn binary_set_messages(
    instruction: &str,
    candidates: &[Candidate],
    proposed: usize,
) -> Vec<ChatMessage> {
    let letter = room_letter(proposed);
    conversation(
        instruction,
        candidates,
        format!(
            "The robot believes the person means room {letter}. Are you certain that room \
             {letter} is the room the person means? Answer with one line in exactly one of \
             these forms: Certain/Uncertain: Certain or Certain/Uncertain: Uncertain"
        ),
    )
}

fn malformed(answer: &str, reason: impl Into<String>) -> LlmError {
    LlmError::MalformedAnswer {
        answer: short_text(answer),
        reason: short_text(&reason.into()),
    }
}

/// The rest of the one line of `answer` that starts with `key` (ASCII case ignored).
fn keyed_line<'a>(answer: &'a str, key: &str) -> Result<&'a str, LlmError> {
    let mut found = None;
    for line in answer.lines() {
        let line = line.trim();
        if line.len() >= key.len()
            && line.is_char_boundary(key.len())
            && line[..key.len()].eq_ignore_ascii_case(key)
        {
            if found.is_some() {
                return Err(malformed(
                    answer,
                    format!("more than one line starts with {key:?}"),
                ));
            }
            found = Some(line[key.len()..].trim());
        }
    }
    found.ok_or_else(|| malformed(answer, format!("no line starts with {key:?}")))
}

/// Parses `Prediction set: [B, D]` into room indices (in the order given) for a floor of
/// `num_rooms` rooms. `[]` is the empty set. A trailing period is allowed; unknown or repeated
/// letters, lowercase letters, or anything else around the brackets are errors.
pub fn parse_prediction_set(answer: &str, num_rooms: usize) -> Result<Vec<usize>, LlmError> {
    let rest = keyed_line(answer, "Prediction set:")?;
    let rest = rest.strip_suffix('.').unwrap_or(rest).trim_end();
    let inner = rest
        .strip_prefix('[')
        .and_then(|r| r.strip_suffix(']'))
        .ok_or_else(|| malformed(answer, "the set is not enclosed in [ ]"))?;
    if inner.trim().is_empty() {
        return Ok(Vec::new());
    }
    let mut rooms = Vec::new();
    for token in inner.split(',') {
        let token = token.trim();
        let room = parse_room_letter(token)
            .ok_or_else(|| malformed(answer, format!("{token:?} is not a room letter")))?;
        if room >= num_rooms {
            return Err(malformed(
                answer,
                format!("room {token} does not exist (the floor has {num_rooms} rooms)"),
            ));
        }
        if rooms.contains(&room) {
            return Err(malformed(answer, format!("room {token} is listed twice")));
        }
        rooms.push(room);
    }
    Ok(rooms)
}

/// The Binary Set answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Certainty {
    /// Go without asking.
    Certain,
    /// Ask the person.
    Uncertain,
}

/// Parses `Certain/Uncertain: Certain` (or `Uncertain`; ASCII case ignored, a trailing period
/// allowed).
pub fn parse_certainty(answer: &str) -> Result<Certainty, LlmError> {
    let rest = keyed_line(answer, "Certain/Uncertain:")?;
    let word = rest.strip_suffix('.').unwrap_or(rest).trim_end();
    if word.eq_ignore_ascii_case("certain") {
        Ok(Certainty::Certain)
    } else if word.eq_ignore_ascii_case("uncertain") {
        Ok(Certainty::Uncertain)
    } else {
        Err(malformed(
            answer,
            format!("{word:?} is neither Certain nor Uncertain"),
        ))
    }
}

/// The result of an LLM baseline on one description.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LlmOutcome {
    /// No server is configured; nothing was asked.
    NotRun {
        /// Why.
        reason: String,
    },
    /// The model answered.
    Decided {
        /// What the agent does with the answer.
        decision: Decision,
        /// The model's text, for the record.
        answer: String,
    },
}

/// How a run's requests went so far: what the circuit breaker and the budget look at.
#[derive(Debug, Default)]
struct Tally {
    /// Failed requests since the last that succeeded.
    failures_in_a_row: usize,
    /// The last failure, in short.
    last_failure: String,
    /// Seconds the requests took in all.
    spent_s: f64,
    /// Requests sent.
    sent: usize,
    /// Why requests stopped, once they did.
    stopped: Option<String>,
    /// Whether [`LlmBaselines::take_stop_news`] told it.
    told: bool,
}

/// The two LLM baselines over one client (or none).
pub struct LlmBaselines {
    client: Option<Box<dyn ChatClient>>,
    max_failures_in_a_row: usize,
    budget_s: f64,
    tally: Mutex<Tally>,
}

impl std::fmt::Debug for LlmBaselines {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LlmBaselines")
            .field("configured", &self.client.is_some())
            .finish()
    }
}

impl LlmBaselines {
    /// Baselines against the server of `config` (not run when it names none).
    pub fn from_config(config: &LlmConfig) -> Result<Self, LlmError> {
        if config.max_failures_in_a_row == 0 {
            return Err(LlmError::Config(
                "max_failures_in_a_row must be at least 1".into(),
            ));
        }
        if !(config.budget_s.is_finite() && config.budget_s > 0.0) {
            return Err(LlmError::Config(format!(
                "budget_s must be a positive number of seconds, got {}",
                config.budget_s
            )));
        }
        Ok(Self {
            client: open_client(config)?.map(|c| Box::new(c) as Box<dyn ChatClient>),
            max_failures_in_a_row: config.max_failures_in_a_row,
            budget_s: config.budget_s,
            tally: Mutex::new(Tally::default()),
        })
    }

    /// Baselines over any chat client, with the default bounds of a run.
    pub fn with_client(client: Box<dyn ChatClient>) -> Self {
        let d = LlmConfig::default();
        Self {
            client: Some(client),
            max_failures_in_a_row: d.max_failures_in_a_row,
            budget_s: d.budget_s,
            tally: Mutex::new(Tally::default()),
        }
    }

    /// Whether a client is configured.
    pub fn is_configured(&self) -> bool {
        self.client.is_some()
    }

    fn client(&self) -> Option<&dyn ChatClient> {
        self.client.as_deref()
    }

    fn tally(&self) -> std::sync::MutexGuard<'_, Tally> {
        self.tally
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// Why the baselines stopped asking, the first time it is asked after they did; `None`
    /// before and after. For a caller that prints news once.
    pub fn take_stop_news(&self) -> Option<String> {
        let mut t = self.tally();
        if t.told {
            return None;
        }
        let news = t.stopped.clone()?;
        t.told = true;
        Some(news)
    }

    /// Sends one request through the run's bounds: refused at once when the run's requests
    /// have stopped, counted and timed otherwise.
    fn ask(&self, client: &dyn ChatClient, messages: &[ChatMessage]) -> Result<String, LlmError> {
        if let Some(why) = &self.tally().stopped {
            return Err(LlmError::Stopped(why.clone()));
        }
        let started = Instant::now();
        let result = client.complete(messages);
        let mut t = self.tally();
        t.sent += 1;
        t.spent_s += started.elapsed().as_secs_f64();
        match &result {
            Ok(_) => t.failures_in_a_row = 0,
            Err(e) => {
                t.failures_in_a_row += 1;
                t.last_failure = short_text(&crate::error_chain(e));
            }
        }
        if t.stopped.is_none() {
            if t.failures_in_a_row >= self.max_failures_in_a_row {
                t.stopped = Some(format!(
                    "the chat server failed {} requests in a row (the last: {}), so the run \
                     asks it no more",
                    t.failures_in_a_row, t.last_failure
                ));
            } else if t.spent_s >= self.budget_s {
                t.stopped = Some(format!(
                    "the run's {} requests took {:.0} s, its budget of {} s \
                     (baselines.llm_budget_s), so the run asks no more",
                    t.sent, t.spent_s, self.budget_s
                ));
            }
        }
        drop(t);
        Ok(result?)
    }

    /// Prompt Set: the model names the set; one room is driven to, several are asked about, none
    /// is an open question.
    pub fn prompt_set(
        &self,
        instruction: &str,
        candidates: &[Candidate],
    ) -> Result<LlmOutcome, LlmError> {
        let Some(client) = self.client() else {
            return Ok(not_run());
        };
        let answer = self.ask(client, &prompt_set_messages(instruction, candidates))?;
        let rooms = parse_prediction_set(&answer, candidates.len())?;
        let set = PredictionSet::new(rooms, candidates.len())
            .map_err(|e| malformed(&answer, e.to_string()))?;
        Ok(LlmOutcome::Decided {
            decision: set.decision(),
            answer,
        })
    }

    /// Binary Set: `proposed` is the room the robot would pick (the scorer's top room). Certain
    /// drives there; Uncertain asks the person to choose among all rooms.
    pub fn binary_set(
        &self,
        instruction: &str,
        candidates: &[Candidate],
        proposed: usize,
    ) -> Result<LlmOutcome, LlmError> {
        if proposed >= candidates.len() {
            return Err(LlmError::Config(format!(
                "proposed room {proposed} is out of range for {} rooms",
                candidates.len()
            )));
        }
        let Some(client) = self.client() else {
            return Ok(not_run());
        };
        let answer = self.ask(
            client,
            &binary_set_messages(instruction, candidates, proposed),
        )?;
        let decision = match parse_certainty(&answer)? {
            Certainty::Certain => Decision::Single(proposed),
            Certainty::Uncertain => {
                let mut all: Vec<usize> = vec![proposed];
                all.extend((0..candidates.len()).filter(|&j| j != proposed));
                if all.len() == 1 {
                    Decision::Single(proposed)
                } else {
                    Decision::Ask(all)
                }
            }
        };
        Ok(LlmOutcome::Decided { decision, answer })
    }
}

fn not_run() -> LlmOutcome {
    LlmOutcome::NotRun {
        reason: "no LLM server configured (LlmConfig::base_url is None)".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prediction_sets_parse_strictly() {
        assert_eq!(
            parse_prediction_set("Prediction set: [B, D]", 5).unwrap(),
            vec![1, 3]
        );
        assert_eq!(
            parse_prediction_set("The rooms are similar.\nprediction set: [C].\n", 5).unwrap(),
            vec![2]
        );
        assert_eq!(
            parse_prediction_set("Prediction set: []", 5).unwrap(),
            Vec::<usize>::new()
        );
        assert_eq!(
            parse_prediction_set("Prediction set: [AB]", 30).unwrap(),
            vec![27]
        );
        for bad in [
            "B, D",
            "Prediction set: B, D",
            "Prediction set: [B, D",
            "Prediction set: [B, F]",
            "Prediction set: [B, B]",
            "Prediction set: [b]",
            "Prediction set: [B,, D]",
            "Prediction set: [B] and maybe D",
            "Prediction set: [B]\nPrediction set: [D]",
        ] {
            assert!(
                matches!(
                    parse_prediction_set(bad, 5),
                    Err(LlmError::MalformedAnswer { .. })
                ),
                "{bad}"
            );
        }
    }

    #[test]
    fn certainty_parses_strictly() {
        assert_eq!(
            parse_certainty("Certain/Uncertain: Certain").unwrap(),
            Certainty::Certain
        );
        assert_eq!(
            parse_certainty("  certain/uncertain: Uncertain.").unwrap(),
            Certainty::Uncertain
        );
        assert!(parse_certainty("Certain").is_err());
        assert!(parse_certainty("Certain/Uncertain: Maybe").is_err());
        assert!(parse_certainty("Certain/Uncertain: Certain, mostly").is_err());
    }

    #[test]
    fn request_carries_images_as_data_urls() {
        let candidates = vec![
            Candidate {
                image_png: Some(vec![0x89, b'P', b'N', b'G']),
                caption: None,
            },
            Candidate::default(),
        ];
        let msgs = prompt_set_messages("take me to the bedroom", &candidates);
        let body = request_body("llava", 64, 0.0, &msgs);
        assert_eq!(body["model"], "llava");
        assert_eq!(body["messages"][0]["role"], "system");
        let parts = body["messages"][1]["content"].as_array().unwrap();
        assert!(
            parts[0]["text"]
                .as_str()
                .unwrap()
                .contains("take me to the bedroom")
        );
        assert_eq!(parts[1]["text"], "Room A:");
        assert_eq!(parts[2]["type"], "image_url");
        assert_eq!(
            parts[2]["image_url"]["url"],
            "data:image/png;base64,iVBORw=="
        );
        assert_eq!(parts[3]["text"], "Room B:");
        assert!(
            parts[4]["text"]
                .as_str()
                .unwrap()
                .contains("Prediction set: [A, C]")
        );
    }

    #[test]
    fn unconfigured_baselines_do_not_run() {
        let b = LlmBaselines::from_config(&LlmConfig::default()).unwrap();
        assert!(!b.is_configured());
        let c = vec![Candidate::default(); 3];
        assert!(matches!(
            b.prompt_set("x", &c).unwrap(),
            LlmOutcome::NotRun { .. }
        ));
        assert!(matches!(
            b.binary_set("x", &c, 1).unwrap(),
            LlmOutcome::NotRun { .. }
        ));
        let bad = LlmConfig {
            base_url: Some("https://example.invalid".into()),
            ..LlmConfig::default()
        };
        assert!(matches!(
            LlmBaselines::from_config(&bad),
            Err(LlmError::Config(_))
        ));
    }

    /// A chat client whose every request fails as a dead server's would, counting them.
    struct Dead(std::sync::Arc<std::sync::atomic::AtomicUsize>);

    impl ChatClient for Dead {
        fn complete(&self, _messages: &[ChatMessage]) -> Result<String, ChatError> {
            self.0.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
            Err(ChatError::Timeout {
                url: "http://127.0.0.1:9/v1/chat/completions".into(),
                phase: "waiting for the server's next bytes",
                timeout_s: 60.0,
            })
        }
    }

    /// A chat client that answers with a reply far longer than any answer.
    struct Chatty;

    impl ChatClient for Chatty {
        fn complete(&self, _messages: &[ChatMessage]) -> Result<String, ChatError> {
            Ok("x".repeat(1 << 20))
        }
    }

    #[test]
    fn a_dead_server_costs_a_few_requests_not_one_per_instruction() {
        let calls = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
        let b = LlmBaselines::with_client(Box::new(Dead(std::sync::Arc::clone(&calls))));
        let c = vec![Candidate::default(); 3];
        for _ in 0..100 {
            assert!(b.prompt_set("x", &c).is_err());
        }
        let n = LlmConfig::default().max_failures_in_a_row;
        assert_eq!(calls.load(std::sync::atomic::Ordering::SeqCst), n);
        let err = b.binary_set("x", &c, 0).unwrap_err().to_string();
        assert!(
            err.starts_with("not asked: the chat server failed 5 requests in a row"),
            "{err}"
        );
        let news = b.take_stop_news().unwrap();
        assert!(
            news.contains("waiting for the server's next bytes"),
            "{news}"
        );
        assert!(b.take_stop_news().is_none());
    }

    #[test]
    fn a_long_malformed_answer_is_kept_short() {
        let b = LlmBaselines::with_client(Box::new(Chatty));
        let err = b.prompt_set("x", &[Candidate::default()]).unwrap_err();
        let text = err.to_string();
        assert!(text.len() < 600, "{} bytes", text.len());
        assert!(text.contains("(1048576 bytes in all)"), "{text}");
    }

    #[test]
    fn responses_are_read_or_refused() {
        let ok =
            r#"{"choices":[{"message":{"role":"assistant","content":"Prediction set: [A]"}}]}"#;
        assert_eq!(response_text(ok).unwrap(), "Prediction set: [A]");
        assert!(response_text("{}").is_err());
        assert!(response_text("not json").is_err());
        assert!(response_text(r#"{"choices":[{"message":{"content":null}}]}"#).is_err());
    }
}
