//! A person at the keyboard for `swpc episode --user terminal`: they type the instruction and
//! answer the agent's questions; the agent draws the floor map with its options lettered when
//! they ask for it.

use std::cell::Cell;
use std::io::{BufRead, Write};
use std::path::PathBuf;

use agent::dialogue::{Answer, Choice, Question, User, question_text};
use benchmark::episode::{FloorScene, OptionsMap};
use experiment::figures::{MapPanel, MapRoom, QualitativeCase, qualitative_figure};

/// A person who reads the agent's words from `output` and types on `input`. The end of the
/// input is an empty answer (the agent then asks again or gives up, as with a silent person).
pub struct TerminalUser<R, W> {
    input: R,
    output: W,
}

impl<R: BufRead, W: Write> TerminalUser<R, W> {
    /// A person reading `output` and typing on `input`.
    pub fn new(input: R, output: W) -> Self {
        TerminalUser { input, output }
    }

    /// Says `text` to the person. A closed terminal is not an error of the episode: the person
    /// simply no longer hears.
    fn say(&mut self, text: &str) {
        let _ = writeln!(self.output, "{text}");
    }

    /// One line typed after `> `, without its line ending; empty at the end of the input.
    fn line(&mut self) -> String {
        let _ = write!(self.output, "> ");
        let _ = self.output.flush();
        let mut line = String::new();
        match self.input.read_line(&mut line) {
            Ok(_) => line.trim().to_string(),
            Err(_) => String::new(),
        }
    }
}

/// Words that say "none of these" ("none of those, the one with the piano").
const NONE_LEADS: &[&str] = &[
    "none of those",
    "none of these",
    "none of them",
    "something else",
    "not any of those",
    "none",
    "neither",
    "no",
];

/// The request in a typed answer that says it is none of the options: "none of those, the one
/// with the piano" is the request "the one with the piano"; `None` when it does not say so.
fn none_request(text: &str) -> Option<String> {
    let lower = text.to_lowercase();
    for lead in NONE_LEADS {
        if let Some(rest) = lower.strip_prefix(lead)
            && (rest.is_empty() || rest.starts_with([',', '.', ';', ':', ' ', '!']))
        {
            return Some(
                text[lead.len()..]
                    .trim_start_matches([',', '.', ';', ':', ' ', '!'])
                    .to_string(),
            );
        }
    }
    None
}

fn tokens(text: &str) -> Vec<String> {
    text.split(|c: char| !c.is_alphanumeric() && c != '-')
        .filter(|w| !w.is_empty())
        .map(str::to_lowercase)
        .collect()
}

/// Words a person puts around a choice without naming it.
const SKIP: &[&str] = &[
    "the", "a", "an", "it", "is", "its", "it's", "one", "please", "i", "mean", "that", "this",
    "thanks", "yes",
];

/// The option a typed answer names: its letter ("b", "B, please", "option A", "I mean C"), or
/// words that only it has ("the small bedroom", "bedroom").
fn named_option<'a>(text: &str, options: &'a [Choice]) -> Option<&'a Choice> {
    let t = tokens(text);
    let content: Vec<&String> = t.iter().filter(|w| !SKIP.contains(&w.as_str())).collect();
    // A letter alone, after "option", "letter", "room" or "choice", or typed as a capital.
    let by_letter: Vec<&Choice> = options
        .iter()
        .filter(|o| {
            let l = o.letter.to_lowercase();
            (content.len() == 1 && *content[0] == l)
                || t.windows(2).any(|w| {
                    matches!(w[0].as_str(), "option" | "letter" | "room" | "choice") && w[1] == l
                })
                || text
                    .split(|c: char| !c.is_alphanumeric())
                    .any(|w| w == o.letter)
        })
        .collect();
    if let [one] = by_letter[..] {
        return Some(one);
    }
    // Words: the one option whose description holds every content word typed.
    if content.is_empty() {
        return None;
    }
    let matching: Vec<&Choice> = options
        .iter()
        .filter(|o| {
            let d = tokens(&o.description);
            content.iter().all(|w| d.contains(w))
        })
        .collect();
    match matching[..] {
        [one] => Some(one),
        _ => None,
    }
}

/// Whether a typed answer says yes (`Some(true)`), no (`Some(false)`), or neither.
fn yes_or_no(text: &str) -> Option<bool> {
    let t = tokens(text);
    let first = t.first()?;
    let denied = t
        .iter()
        .any(|w| w == "not" || w == "doesn't" || w == "isn't");
    match first.as_str() {
        "no" | "n" | "nope" | "not" | "never" => Some(false),
        "yes" | "y" | "yeah" | "yep" | "sure" | "correct" | "right" | "it" if !denied => Some(true),
        _ if denied => Some(false),
        _ => None,
    }
}

impl<R: BufRead, W: Write> TerminalUser<R, W> {
    /// Reads an answer to a question with options until it names one, says none of them
    /// (confirmed first when it says so only by naming none), or asks for the map.
    fn choose(&mut self, options: &[Choice], something_else: bool) -> Answer {
        loop {
            let text = self.line();
            if text.eq_ignore_ascii_case("map") {
                return Answer::ShowMap { text };
            }
            if let Some(o) = named_option(&text, options) {
                return Answer::Pick {
                    letter: o.letter.clone(),
                    text,
                };
            }
            if text.is_empty() {
                // The end of the input, or a silent person: none of them, with nothing more.
                return Answer::MoreDetail {
                    request: String::new(),
                    text,
                };
            }
            if something_else && let Some(request) = none_request(&text) {
                return Answer::MoreDetail { request, text };
            }
            let letters: Vec<&str> = options.iter().map(|o| o.letter.as_str()).collect();
            if !something_else {
                self.say(&format!(
                    "agent: I did not catch that. Please type one of {}.",
                    letters.join(", ")
                ));
                continue;
            }
            // Words that name no option: make sure before dropping every option.
            self.say(&format!(
                "agent: I did not catch which one. Is it none of these? Say yes (and describe the \
                 room), or type one of {}.",
                letters.join(", ")
            ));
            let confirm = self.line();
            if let Some(o) = named_option(&confirm, options) {
                return Answer::Pick {
                    letter: o.letter.clone(),
                    text: confirm,
                };
            }
            if confirm.is_empty() || yes_or_no(&confirm) == Some(true) {
                return Answer::MoreDetail {
                    request: text,
                    text: confirm,
                };
            }
            if let Some(request) = none_request(&confirm) {
                let request = if request.is_empty() { text } else { request };
                return Answer::MoreDetail {
                    request,
                    text: confirm,
                };
            }
        }
    }
}

impl<R: BufRead, W: Write> User for TerminalUser<R, W> {
    fn instruction(&mut self) -> String {
        self.say("agent: Where would you like to go?");
        self.line()
    }

    fn answer(&mut self, question: &Question) -> Answer {
        self.say(&format!("agent: {}", question_text(question)));
        match question {
            Question::Open | Question::More => {
                let text = self.line();
                Answer::MoreDetail {
                    request: text.clone(),
                    text,
                }
            }
            Question::Choose(options) | Question::Kind(options) => {
                for o in options {
                    self.say(&format!("  {}: {}", o.letter, o.description));
                }
                self.say(
                    "(type a letter or the words of one; `map` to see the options on the floor \
                     map; or, if it is none of these, say so and describe the room)",
                );
                self.choose(options, true)
            }
            Question::Size(options) => {
                for o in options {
                    self.say(&format!("  {}: {}", o.letter, o.description));
                }
                self.choose(options, false)
            }
            Question::YesNo(_) => loop {
                let text = self.line();
                match yes_or_no(&text) {
                    Some(true) => return Answer::Yes { text },
                    Some(false) => return Answer::No { text },
                    None if text.is_empty() => return Answer::No { text },
                    None => self.say("agent: Please answer yes or no."),
                }
            },
        }
    }

    fn hear(&mut self, text: &str) {
        self.say(&format!("agent: {text}"));
    }
}

/// The floor map with the offered rooms filled and lettered, written as PNG files
/// `options-<n>.png` into `dir`; the agent tells the person where, in the dialogue.
pub struct LetteredMap {
    dir: PathBuf,
    drawn: Cell<usize>,
}

impl LetteredMap {
    /// Maps written into `dir` (created on the first request).
    pub fn new(dir: PathBuf) -> Self {
        LetteredMap {
            dir,
            drawn: Cell::new(0),
        }
    }
}

impl OptionsMap for LetteredMap {
    fn show(&self, scene: &FloorScene, options: &[(String, usize)]) -> Result<String, String> {
        std::fs::create_dir_all(&self.dir)
            .map_err(|e| format!("cannot create {}: {e}", self.dir.display()))?;
        let n = self.drawn.get() + 1;
        self.drawn.set(n);
        let path = self.dir.join(format!("options-{n}.png"));
        let rooms: Vec<MapRoom> = scene
            .floor
            .regions
            .iter()
            .enumerate()
            .map(|(i, r)| MapRoom {
                polygon: r.footprint.clone(),
                // Letters in brackets, so that no letter reads as a room-type code.
                label: options
                    .iter()
                    .find(|(_, room)| *room == i)
                    .map(|(letter, _)| format!("[{letter}]"))
                    .unwrap_or_default(),
            })
            .collect();
        let case = QualitativeCase {
            heading: format!("{}: the rooms I mean by each letter", scene.id),
            rooms,
            // The agent does not know which room is meant: nothing is outlined.
            intended: usize::MAX,
            panels: vec![MapPanel {
                title: format!("{} options", options.len()),
                set: options.iter().map(|(_, room)| *room).collect(),
                colour: [70, 130, 200],
            }],
        };
        qualitative_figure(&path, &case).map_err(|e| e.to_string())?;
        // The dialogue tells the person these words (the terminal prints what it hears), so
        // they are not printed here as well.
        Ok(format!(
            "Here they are on the floor map, lettered: {}",
            path.display()
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use agent::dialogue::Feature;

    fn ask(input: &str, question: &Question) -> (Answer, String) {
        let mut out = Vec::new();
        let answer = TerminalUser::new(input.as_bytes(), &mut out).answer(question);
        (answer, String::from_utf8(out).unwrap())
    }

    #[test]
    fn typed_answers_become_picks_requests_and_map_requests() {
        let q = Question::Choose(Choice::lettered(
            ["the bedroom with a bed", "the kitchen"].map(String::from),
        ));
        let (a, shown) = ask("b\n", &q);
        assert!(
            matches!(a, Answer::Pick { ref letter, .. } if letter == "B"),
            "{a:?}"
        );
        assert!(shown.contains("A: the bedroom with a bed") && shown.contains("B: the kitchen"));
        assert!(matches!(ask("Map\n", &q).0, Answer::ShowMap { .. }));
        match ask("None of those, the one with the piano\n", &q).0 {
            Answer::MoreDetail { request, .. } => assert_eq!(request, "the one with the piano"),
            other => panic!("{other:?}"),
        }
        // The end of the input is an empty answer, never a panic.
        match ask("", &q).0 {
            Answer::MoreDetail { request, .. } => assert!(request.is_empty()),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_person_is_understood_in_their_own_words() {
        let q = Question::Choose(Choice::lettered(
            ["the small bedroom", "the large bedroom", "the kitchen"].map(String::from),
        ));
        let picks = |input: &str| match ask(input, &q).0 {
            Answer::Pick { letter, .. } => letter,
            other => panic!("{input:?}: {other:?}"),
        };
        assert_eq!(picks("A, please\n"), "A");
        assert_eq!(picks("option b\n"), "B");
        assert_eq!(picks("I mean C.\n"), "C");
        assert_eq!(picks("the large one\n"), "B");
        assert_eq!(picks("kitchen\n"), "C");
        // Words that name no option are confirmed before the options are dropped.
        let (a, shown) = ask("the one with the piano\nyes\n", &q);
        match a {
            Answer::MoreDetail { request, .. } => assert_eq!(request, "the one with the piano"),
            other => panic!("{other:?}"),
        }
        assert!(shown.contains("none of these"), "{shown}");
        // ... and a letter at the confirmation still picks.
        let (a, _) = ask("hmm\nthe second one, B\n", &q);
        assert!(
            matches!(a, Answer::Pick { ref letter, .. } if letter == "B"),
            "{a:?}"
        );
    }

    #[test]
    fn yes_no_kind_and_size_questions_are_answered_in_words() {
        let yes_no = Question::YesNo(Feature::Has("a desk".into()));
        assert!(matches!(ask("yes\n", &yes_no).0, Answer::Yes { .. }));
        assert!(matches!(
            ask("No, it doesn't\n", &yes_no).0,
            Answer::No { .. }
        ));
        assert!(matches!(ask("maybe\nnope\n", &yes_no).0, Answer::No { .. }));
        let kind = Question::Kind(Choice::lettered(
            ["a bedroom", "a bathroom"].map(String::from),
        ));
        assert!(
            matches!(ask("bathroom\n", &kind).0, Answer::Pick { ref letter, .. } if letter == "B")
        );
        let size = Question::Size(Choice::lettered(
            ["small", "medium-sized", "large"].map(String::from),
        ));
        assert!(
            matches!(ask("large\n", &size).0, Answer::Pick { ref letter, .. } if letter == "C")
        );
    }
}
