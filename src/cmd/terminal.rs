//! A person at the keyboard for `swpc episode --user terminal`: they type the instruction and
//! answer the agent's questions; the agent draws the floor map with its options lettered when
//! they ask for it.

use std::cell::Cell;
use std::io::{BufRead, Write};
use std::path::PathBuf;

use agent::dialogue::{Answer, Question, User};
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

/// The request in a typed answer that is not a letter: "none of those, the one with the piano"
/// is the request "the one with the piano".
fn request_of(text: &str) -> String {
    let lower = text.to_lowercase();
    for lead in ["none of those", "none of them", "none", "neither", "no"] {
        if let Some(rest) = lower.strip_prefix(lead)
            && (rest.is_empty() || rest.starts_with([',', '.', ';', ':', ' ', '!']))
        {
            return text[lead.len()..]
                .trim_start_matches([',', '.', ';', ':', ' ', '!'])
                .to_string();
        }
    }
    text.to_string()
}

impl<R: BufRead, W: Write> User for TerminalUser<R, W> {
    fn instruction(&mut self) -> String {
        self.say("agent: Where would you like to go?");
        self.line()
    }

    fn answer(&mut self, question: &Question) -> Answer {
        match question {
            Question::Open => {
                self.say(
                    "agent: I'm not sure which room you mean. Could you tell me more about it?",
                );
                let text = self.line();
                Answer::MoreDetail {
                    request: text.clone(),
                    text,
                }
            }
            Question::Choose(options) => {
                self.say(&format!(
                    "agent: I found {} rooms that could match. Which one do you mean?",
                    options.len()
                ));
                for o in options {
                    self.say(&format!("  {}: {}", o.letter, o.description));
                }
                self.say(
                    "(type a letter; `map` to see the options on the floor map; or, if it is none \
                     of these, say so and describe the room)",
                );
                let text = self.line();
                if text.eq_ignore_ascii_case("map") {
                    return Answer::ShowMap { text };
                }
                let letter = text.trim_end_matches(['.', '!']).trim();
                match options
                    .iter()
                    .find(|o| o.letter.eq_ignore_ascii_case(letter))
                {
                    Some(o) => Answer::Pick {
                        letter: o.letter.clone(),
                        text,
                    },
                    None => Answer::MoreDetail {
                        request: request_of(&text),
                        text,
                    },
                }
            }
        }
    }
}

/// The floor map with the offered rooms filled and lettered, written as PNG files
/// `options-<n>.png` into `dir`; the agent tells the person where (on standard error, where the
/// dialogue runs).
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
        let said = format!(
            "Here they are on the floor map, lettered: {}",
            path.display()
        );
        eprintln!("agent: {said}");
        Ok(said)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use agent::dialogue::Choice;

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
        assert_eq!(request_of("nothing like that"), "nothing like that");
    }
}
