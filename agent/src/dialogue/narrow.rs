//! [`super::Strategy::Narrow`]: a belief over the rooms, questions that split it, and at most
//! a few rooms named apart.
//!
//! The belief starts from the first set: each room of the set weighted by its score, each room
//! outside it by its score times [`super::DialogueConfig::outside_weight`]. Every question has
//! a model of its answers: for each room, the probability that the person who means that room
//! gives each answer, from the agent's confidence in what it perceived, each word as often as it
//! was measured true on the calibration floors (a type word through the type confusion
//! [`crate::perceive::TYPE_TRUE`], so that a room read as a lounge answers "a living room" about
//! as often as it is one; an object by the precision of its rank; a size is measured and almost
//! certain). An answer multiplies the belief by its probabilities
//! (Bayes), so a misread room loses weight without being ruled out. The agent asks the question
//! of greatest expected information gain over the belief, until the rooms it can name apart in
//! one question hold [`super::DialogueConfig::name_mass`] of it; then it names them. When no
//! short question is worth asking and the rooms it could name hold too little of the belief
//! (or the person just picked one it is unsure of), it asks the person to say more, as it does
//! first when the set is too large for one question. A more detailed description ("something
//! else: the one with the piano") is heard ([`super::listen`]) and scored, and its scores join
//! the belief as one more piece of evidence.

use super::refer::{self, SIZE_TRUST, refer};
use super::{
    Answer, Choice, DialogueEnd, DialogueError, DialogueOutcome, Feature, Question, Round, Session,
    parse_room_letter, top_remaining,
};
use crate::perceive::{FloorPercept, SizeWord, type_with_article, with_article};

/// The share of a type answer's probability spread evenly over its answers: the person may
/// slip, and the confusion measured is an average.
const TYPE_NOISE: f64 = 0.05;
/// What an object or a neighbour the agent sees with confidence c counts for: a yes with
/// probability `SEEN_FLOOR + SEEN_SPAN * c`.
const SEEN_FLOOR: f64 = 0.1;
const SEEN_SPAN: f64 = 0.8;
/// The probability that the person names an option that is not their room.
const CONFUSE: f64 = 0.02;
/// The least expected information gain worth a narrowing question, bits.
const MIN_GAIN_BITS: f64 = 0.05;
/// How many of the likeliest rooms the questions are drawn from.
const CONSIDERED: usize = 12;
/// How much a scored description's probability counts at least, so that one description never
/// rules a room out alone.
const SCORE_FLOOR: f64 = 1e-3;
/// The chance that an object whose colour the agent did not read has the colour asked about.
const UNKNOWN_COLOUR: f64 = 0.1;
/// The share of the best question's expected gain a type question needs to be asked first.
const KIND_FIRST: f64 = 0.6;
/// The share of the belief the room a person picks must hold for the agent to go there at
/// once; below it the agent asks one more question first.
const PICK_SURE: f64 = 0.85;
/// The least share of the belief that makes a room worth reading out beside another.
const CONTEXT_MASS: f64 = 0.02;
/// The least share of the belief that makes a room one the options' words should rule out
/// where a sure word can: a room the agent all but ruled out may still be the person's, and
/// words true of it would mislead them into picking another.
const CONTEXT_FLOOR: f64 = 0.002;

/// A probability over the floor's rooms.
#[derive(Debug, Clone, PartialEq)]
struct Belief(Vec<f64>);

impl Belief {
    fn new(probs: &[f64], set: &[usize], outside_weight: f64) -> Belief {
        let b = probs
            .iter()
            .enumerate()
            .map(|(r, &p)| {
                if set.contains(&r) {
                    p
                } else {
                    p * outside_weight
                }
            })
            .collect();
        let mut b = Belief(b);
        b.normalise();
        b
    }

    fn normalise(&mut self) {
        let z: f64 = self.0.iter().sum();
        if z > 0.0 && z.is_finite() {
            for x in &mut self.0 {
                *x /= z;
            }
        } else {
            let n = self.0.len().max(1) as f64;
            self.0.iter_mut().for_each(|x| *x = 1.0 / n);
        }
    }

    fn update(&mut self, like: impl Fn(usize) -> f64) {
        for (r, x) in self.0.iter_mut().enumerate() {
            *x *= like(r);
        }
        self.normalise();
    }

    /// Rooms by belief, largest first (ties: lower position).
    fn ranked(&self) -> Vec<usize> {
        let mut r: Vec<usize> = (0..self.0.len()).collect();
        r.sort_by(|&a, &b| self.0[b].total_cmp(&self.0[a]).then(a.cmp(&b)));
        r
    }

    fn entropy(&self) -> f64 {
        entropy(&self.0)
    }
}

fn entropy(p: &[f64]) -> f64 {
    entropy_of(p.iter().copied())
}

fn entropy_of(p: impl Iterator<Item = f64>) -> f64 {
    p.filter(|&x| x > 0.0).map(|x| -x * x.log2()).sum()
}

/// A question the agent may ask, with what it needs to model the answers.
#[derive(Debug, Clone, PartialEq)]
enum Ask {
    /// Name these rooms; `answers[room]` is the agent's model of what the person who means
    /// `room` answers (one probability per option, then "something else").
    Choose {
        rooms: Vec<usize>,
        words: Vec<String>,
        answers: Vec<Vec<f64>>,
    },
    /// Which of these types (or something else).
    Kind { types: Vec<&'static str> },
    /// Small, medium-sized or large.
    Size,
    /// Does it have this object (with this colour)?
    Has {
        object: &'static str,
        colour: Option<&'static str>,
    },
    /// Is it next to a room of this type?
    NextTo { kind: &'static str },
    /// Could you tell me more about it? (The answer is heard and scored, not modelled.)
    Describe,
}

const SIZES: [SizeWord; 3] = [SizeWord::Small, SizeWord::Medium, SizeWord::Large];

fn size_name(s: SizeWord) -> &'static str {
    match s {
        SizeWord::Small => "small",
        SizeWord::Medium => "medium-sized",
        SizeWord::Large => "large",
    }
}

impl Ask {
    fn answers(&self) -> usize {
        match self {
            Ask::Choose { rooms, .. } => rooms.len() + 1,
            Ask::Kind { types } => types.len() + 1,
            Ask::Size => SIZES.len(),
            Ask::Has { .. } | Ask::NextTo { .. } => 2,
            Ask::Describe => 1,
        }
    }

    /// The probability that the person who means `room` gives answer `a` (answers in the order
    /// of the options; "something else" last; yes before no).
    fn likelihood(&self, a: usize, room: usize, floor: &FloorPercept) -> f64 {
        let mut row = vec![0.0; self.answers()];
        self.answer_row(room, floor, &mut row);
        row[a]
    }

    /// [`Ask::likelihood`] of every answer for the person who means `room`, into `row` (one
    /// entry per answer): what depends on the room alone is worked out once for all its
    /// answers, since this runs for every room and candidate question of every dialogue.
    fn answer_row(&self, room: usize, floor: &FloorPercept, row: &mut [f64]) {
        let Some(r) = floor.rooms.get(room) else {
            row.fill(1.0 / self.answers() as f64);
            return;
        };
        let yes_no = |row: &mut [f64], p: f64| {
            let yes = SEEN_FLOOR + SEEN_SPAN * p;
            row[0] = yes;
            row[1] = 1.0 - yes;
        };
        match self {
            Ask::Choose { answers, .. } => {
                let known = answers.get(room);
                for (a, x) in row.iter_mut().enumerate() {
                    *x = known.and_then(|p| p.get(a)).copied().unwrap_or(CONFUSE);
                }
            }
            Ask::Kind { types: ts } => {
                // The person says one of the offered words that are true of their room (a
                // lounge may be a living room too), or something else when none is; how likely
                // each word is true comes from the type confusion measured on the calibration
                // floors.
                let n = ts.len();
                let (true_of, rest) = row.split_at_mut(n);
                for (q, t) in true_of.iter_mut().zip(ts) {
                    *q = r.word_probability(t);
                }
                let none: f64 = true_of.iter().map(|q| 1.0 - q).product();
                let total: f64 = true_of.iter().sum();
                let spread = TYPE_NOISE / (n + 1) as f64;
                for q in true_of.iter_mut() {
                    let p = if total > 0.0 {
                        (1.0 - none) * *q / total
                    } else {
                        0.0
                    };
                    *q = (1.0 - TYPE_NOISE) * p + spread;
                }
                rest[0] = (1.0 - TYPE_NOISE) * none + spread;
            }
            Ask::Size => {
                for (x, &s) in row.iter_mut().zip(&SIZES) {
                    *x = if r.size == s {
                        SIZE_TRUST
                    } else {
                        (1.0 - SIZE_TRUST) / 2.0
                    };
                }
            }
            Ask::Has { object, colour } => {
                let named = r.objects.iter().find(|o| o.object.word == *object);
                let p = match (named, colour) {
                    (_, None) => r.object_confidence(object),
                    (Some(o), Some(c)) if o.colour.word == *c => {
                        o.object.confidence * o.colour.confidence
                    }
                    (Some(o), Some(_)) => o.object.confidence * (1.0 - o.colour.confidence) * 0.3,
                    // Glimpsed or unseen: its colour is anyone's guess.
                    (None, Some(_)) => r.object_confidence(object) * UNKNOWN_COLOUR,
                };
                yes_no(row, p);
            }
            Ask::NextTo { kind } => yes_no(row, refer::next_to(r, kind, floor)),
            Ask::Describe => row.fill(1.0),
        }
    }

    /// The expected information gain of asking, in bits.
    fn gain(&self, belief: &Belief, floor: &FloorPercept) -> f64 {
        let h0 = belief.entropy();
        let answers = self.answers();
        // joint[a][r]: the belief in room r times the probability of answer a from it.
        let rooms = belief.0.len();
        let mut joint = vec![0.0; answers * rooms];
        let mut row = vec![0.0; answers];
        for (r, &b) in belief.0.iter().enumerate() {
            self.answer_row(r, floor, &mut row);
            for (a, &l) in row.iter().enumerate() {
                joint[a * rooms + r] = b * l;
            }
        }
        let mut expected = 0.0;
        for joint in joint.chunks_exact(rooms.max(1)) {
            let pa: f64 = joint.iter().sum();
            if pa > 0.0 {
                expected += pa * entropy_of(joint.iter().map(|x| x / pa));
            }
        }
        h0 - expected
    }

    /// The question as the person hears it, and the rooms behind its options (for a map).
    fn question(&self) -> (Question, Vec<usize>) {
        match self {
            Ask::Choose { rooms, words, .. } => (
                Question::Choose(Choice::lettered(words.iter().cloned())),
                rooms.clone(),
            ),
            Ask::Kind { types } => (
                Question::Kind(Choice::lettered(types.iter().map(|t| type_with_article(t)))),
                Vec::new(),
            ),
            Ask::Size => (
                Question::Size(Choice::lettered(
                    SIZES.iter().map(|&s| size_name(s).to_string()),
                )),
                Vec::new(),
            ),
            Ask::Has { object, colour } => {
                let phrase = match colour {
                    Some(c) => with_article(&format!("{c} {object}")),
                    None => with_article(object),
                };
                (Question::YesNo(Feature::Has(phrase)), Vec::new())
            }
            Ask::NextTo { kind } => (
                Question::YesNo(Feature::NextTo(type_with_article(kind))),
                Vec::new(),
            ),
            Ask::Describe => (Question::More, Vec::new()),
        }
    }
}

/// What the dialogue has learned beside the belief.
#[derive(Debug, Default)]
struct Asked {
    /// The type the person said their room is.
    stated: Option<&'static str>,
    size: bool,
    features: Vec<Ask>,
    /// The rooms the person picked that the agent was not sure enough of to act on.
    unsure_picks: Vec<usize>,
    /// The options read out in each question that named rooms, with the room the person
    /// picked among them: the same options read again would get the same answer.
    offered: Vec<(Vec<usize>, Vec<String>, usize)>,
    /// Whether the next question must narrow rather than name (after an unsure pick).
    skip_naming: bool,
    /// The options the person said were none of theirs, room and words: never offered again in
    /// the same words.
    rejected: Vec<(usize, String)>,
    /// The types the person said their room is none of: never offered again (asked again,
    /// they would get the same answer, which is no new evidence).
    denied_types: Vec<&'static str>,
}

/// What the person who means each room of the floor answers to the options `exprs`: an
/// option whose words fit their room (as far as the agent can tell) is picked, one of several
/// in proportion to how well each fits; none that fits is "something else".
fn answer_model(
    exprs: &[refer::Expression],
    floor: &FloorPercept,
    stated: Option<&'static str>,
) -> Vec<Vec<f64>> {
    floor
        .rooms
        .iter()
        .map(|room| {
            let fits: Vec<f64> = exprs
                .iter()
                .map(|e| e.fit_of(room, floor, stated).clamp(0.0, 1.0))
                .collect();
            let none = fits.iter().map(|f| 1.0 - f).product::<f64>();
            let total: f64 = fits.iter().sum();
            let mut p: Vec<f64> = fits
                .iter()
                .map(|f| {
                    if total > 0.0 {
                        (1.0 - none) * f / total
                    } else {
                        0.0
                    }
                })
                .collect();
            p.push(none);
            // The person may slip: a little of every answer.
            let n = p.len() as f64;
            p.iter()
                .map(|x| (1.0 - CONFUSE * n) * x + CONFUSE)
                .collect()
        })
        .collect()
}

/// The rooms the agent can name apart in one question, likeliest first, with their words:
/// each worded to rule out the others offered and, where it can, the other rooms the person
/// may mean.
fn naming(
    belief: &Belief,
    floor: &FloorPercept,
    stated: Option<&'static str>,
    rejected: &[(usize, String)],
    most: usize,
) -> Ask {
    let ranked = belief.ranked();
    // The rooms the person may still mean: those that hold a share of the belief.
    let context: Vec<usize> = ranked
        .iter()
        .copied()
        .take(CONSIDERED)
        .filter(|&r| belief.0[r] >= CONTEXT_FLOOR)
        .collect();
    let mut rooms: Vec<usize> = Vec::new();
    let mut exprs: Vec<refer::Expression> = Vec::new();
    for &r in ranked.iter().take(CONSIDERED) {
        if rooms.len() == most {
            break;
        }
        // A room the answers so far have all but ruled out (a size the person denied, a type
        // they did not say) is not read out: it costs the person words for nothing.
        if !rooms.is_empty() && belief.0[r] < CONTEXT_MASS {
            break;
        }
        let mut trial = rooms.clone();
        trial.push(r);
        let trial_exprs: Vec<refer::Expression> = (0..trial.len())
            .map(|i| refer(floor, &trial, i, stated, &context))
            .collect();
        let texts_differ = trial_exprs
            .iter()
            .enumerate()
            .all(|(i, e)| trial_exprs.iter().skip(i + 1).all(|f| f.text != e.text));
        // A room that cannot be told apart from one already named waits for a later question:
        // two options never read the same.
        let fresh = trial
            .iter()
            .zip(&trial_exprs)
            .all(|(&r, e)| !rejected.iter().any(|(x, t)| *x == r && *t == e.text));
        if texts_differ && fresh && trial_exprs.iter().all(|e| e.distinct) {
            rooms = trial;
            exprs = trial_exprs;
        }
    }
    Ask::Choose {
        words: exprs.iter().map(|e| e.text.clone()).collect(),
        answers: answer_model(&exprs, floor, stated),
        rooms,
    }
}

/// The narrowing questions worth considering now.
fn candidates(
    belief: &Belief,
    floor: &FloorPercept,
    asked: &Asked,
    most_options: usize,
) -> Vec<Ask> {
    let top: Vec<usize> = belief.ranked().into_iter().take(CONSIDERED).collect();
    let mut out = Vec::new();
    if asked.stated.is_none() {
        // The types by the belief they hold, as the agent reads the rooms.
        let mut mass: Vec<(&'static str, f64)> = Vec::new();
        for &r in &top {
            if let Some(room) = floor.rooms.get(r) {
                let fresh = room
                    .types
                    .iter()
                    .filter(|t| !asked.denied_types.contains(&t.word));
                for t in fresh.take(3) {
                    let m = belief.0[r] * room.word_probability(t.word);
                    match mass.iter_mut().find(|(w, _)| *w == t.word) {
                        Some((_, x)) => *x += m,
                        None => mass.push((t.word, m)),
                    }
                }
            }
        }
        mass.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(b.0)));
        for n in 1..most_options {
            let types: Vec<&'static str> = mass.iter().take(n).map(|(w, _)| *w).collect();
            if types.len() == n {
                out.push(Ask::Kind { types });
            }
        }
    }
    if !asked.size {
        out.push(Ask::Size);
    }
    let mut features: Vec<Ask> = Vec::new();
    for &r in &top {
        let Some(room) = floor.rooms.get(r) else {
            continue;
        };
        for o in room.objects.iter().filter(|o| o.object.confidence >= 0.5) {
            features.push(Ask::Has {
                object: o.object.word,
                colour: None,
            });
            if o.colour.confidence >= 0.6 {
                features.push(Ask::Has {
                    object: o.object.word,
                    colour: Some(o.colour.word),
                });
            }
        }
        for &n in &room.neighbours {
            if let Some(t) = floor.rooms.get(n).and_then(|n| n.type_word())
                && t.confidence >= 0.5
            {
                features.push(Ask::NextTo { kind: t.word });
            }
        }
    }
    for f in features {
        if !asked.features.contains(&f) && !out.contains(&f) {
            out.push(f);
        }
    }
    out
}

/// The question to ask now: the rooms named apart once they hold enough of the belief (or when
/// no other question is worth it), else the narrowing question of greatest expected gain.
fn next_ask(s: &Session<'_>, belief: &Belief, asked: &Asked) -> Ask {
    let floor = s.percept;
    let name = naming(
        belief,
        floor,
        asked.stated,
        &asked.rejected,
        s.config.max_options - 1,
    );
    let named_mass = match &name {
        Ask::Choose { rooms, .. } => rooms.iter().map(|&r| belief.0[r]).sum::<f64>(),
        _ => 0.0,
    };
    if named_mass >= s.config.name_mass && !asked.skip_naming {
        return name;
    }
    let mut best: Option<(f64, Ask)> = None;
    let mut best_kind: Option<(f64, Ask)> = None;
    for ask in candidates(belief, floor, asked, s.config.max_options) {
        let g = ask.gain(belief, floor);
        if matches!(ask, Ask::Kind { .. }) && best_kind.as_ref().is_none_or(|(b, _)| g > *b + 1e-12)
        {
            best_kind = Some((g, ask.clone()));
        }
        if best.as_ref().is_none_or(|(b, _)| g > *b + 1e-12) {
            best = Some((g, ask));
        }
    }
    // The type first while the likely rooms span types: it is the word a person thinks of
    // their room in, and the options after it can use their word.
    if let (Some((gk, _)), Some((g, _))) = (&best_kind, &best)
        && *gk >= KIND_FIRST * *g
    {
        best = best_kind;
    }
    // No short question is worth asking: the rooms are named when they hold enough of the
    // belief, else the person is asked to say more (after an unsure pick too: the rooms named
    // again would get the same pick, which tells nothing).
    match best {
        Some((g, ask)) if g >= MIN_GAIN_BITS => ask,
        _ if asked.skip_naming || named_mass < s.config.name_mass => Ask::Describe,
        _ => name,
    }
}

/// Takes what the person said of their room in `text` as answers: each fact once, as if the
/// agent had asked it ([`Ask::likelihood`]), and never asked after.
fn listen(text: &str, belief: &mut Belief, asked: &mut Asked, floor: &FloorPercept) {
    let heard = super::listen::hear(text);
    let mut facts: Vec<(Ask, usize)> = Vec::new();
    // The type heard is not taken as said: options would then be called by it whatever the
    // agent reads them as, and a type question weighs the answer by the type confusion.
    if let Some(size) = heard.size
        && !asked.size
    {
        asked.size = true;
        if let Some(i) = SIZES.iter().position(|&s| s == size) {
            facts.push((Ask::Size, i));
        }
    }
    let objects = heard.objects.into_iter().map(|object| Ask::Has {
        object,
        colour: None,
    });
    let neighbours = heard
        .neighbours
        .into_iter()
        .map(|kind| Ask::NextTo { kind });
    for ask in objects.chain(neighbours) {
        if !asked.features.contains(&ask) {
            asked.features.push(ask.clone());
            facts.push((ask, 0));
        }
    }
    for (ask, a) in facts {
        belief.update(|r| ask.likelihood(a, r, floor));
    }
}

/// Takes a description the person added: what the agent hears in it, then its scores, joined
/// to the belief as one more piece of evidence that never rules a room out alone.
fn take_description(
    s: &mut Session<'_>,
    request: &str,
    belief: &mut Belief,
    asked: &mut Asked,
) -> Result<(), DialogueError> {
    listen(request, belief, asked, s.percept);
    let probs = s.score(request, &[])?.probs;
    if !probs.is_empty() {
        let k = probs.len() as f64;
        belief.update(|r| {
            (probs.get(r).copied().unwrap_or(0.0) + SCORE_FLOOR) / (1.0 + k * SCORE_FLOOR)
        });
    }
    Ok(())
}

/// Runs the strategy from the first round.
pub(super) fn run(mut s: Session<'_>, first: Round) -> Result<DialogueOutcome, DialogueError> {
    let mut round = first;
    // An empty set (or a request without a room): open questions until a set forms.
    while round.description.is_none() || round.set.is_empty() {
        if s.questions >= s.config.max_questions {
            let chosen = top_remaining(&round.probs, &[]);
            return Ok(s.end(chosen, DialogueEnd::GaveUp));
        }
        if let Answer::MoreDetail { request, .. } = s.ask(&Question::Open, &[]) {
            round = s.score(&request, &[])?;
        }
    }
    if let [room] = round.set[..] {
        return Ok(s.end(Some(room), DialogueEnd::Decided));
    }
    let mut belief = Belief::new(&round.probs, &round.set, s.config.outside_weight);
    let mut asked = Asked::default();
    if let Some(d) = &round.description {
        listen(d, &mut belief, &mut asked, s.percept);
    }
    // A set too large to name in one question: the person is first asked to say more, in
    // their own words, which the agent hears and scores (one open question tells more than a
    // yes or no on what the agent may have misread).
    if s.config.describe_first
        && round.set.len() >= s.config.max_options
        && let Answer::MoreDetail { request, .. } = s.ask(&Question::Open, &[])
    {
        take_description(&mut s, &request, &mut belief, &mut asked)?;
    }
    loop {
        if s.questions >= s.config.max_questions {
            let chosen = belief.ranked().first().copied();
            if let Some(room) = chosen {
                let words = refer(s.percept, &[room], 0, asked.stated, &[]).text;
                s.tell(format!("I'll take you to {words}."));
            }
            return Ok(s.end(chosen, DialogueEnd::GaveUp));
        }
        let ask = next_ask(&s, &belief, &asked);
        asked.skip_naming = false;
        // The same options read again would get the same answer: a room the person picked
        // from them is taken (they have said it twice, in effect).
        if let Ask::Choose { rooms, words, .. } = &ask
            && let Some(&(_, _, room)) = asked
                .offered
                .iter()
                .find(|(r, w, _)| r == rooms && w == words)
        {
            let i = rooms.iter().position(|&r| r == room).unwrap_or(0);
            s.tell(format!("Okay, going to {}.", words[i]));
            return Ok(s.end(Some(room), DialogueEnd::Picked));
        }
        let (question, offered) = ask.question();
        let answer = s.ask(&question, &offered);
        let floor = s.percept;
        let update = |a: usize, belief: &mut Belief| {
            belief.update(|r| ask.likelihood(a, r, floor));
        };
        match (&ask, answer) {
            (Ask::Choose { rooms, words, .. }, Answer::Pick { letter, .. }) => {
                if let Some(i) = parse_room_letter(&letter).filter(|&i| i < rooms.len()) {
                    // The pick is evidence too: words true of the person's room may be true of
                    // another room the agent misread. The agent goes when the room picked
                    // holds most of the belief, else after one more question (a second pick is
                    // taken as said).
                    update(i, &mut belief);
                    asked.offered.push((rooms.clone(), words.clone(), rooms[i]));
                    let sure = belief.0[rooms[i]] >= PICK_SURE;
                    let again = asked.unsure_picks.contains(&rooms[i]);
                    if sure || again || s.questions >= s.config.max_questions {
                        s.tell(format!("Okay, going to {}.", words[i]));
                        return Ok(s.end(Some(rooms[i]), DialogueEnd::Picked));
                    }
                    asked.unsure_picks.push(rooms[i]);
                    asked.skip_naming = true;
                }
            }
            (Ask::Kind { types: ts }, Answer::Pick { letter, .. }) => {
                if let Some(i) = parse_room_letter(&letter).filter(|&i| i < ts.len()) {
                    update(i, &mut belief);
                    asked.stated = Some(ts[i]);
                }
            }
            (Ask::Size, Answer::Pick { letter, .. }) => {
                if let Some(i) = parse_room_letter(&letter).filter(|&i| i < SIZES.len()) {
                    update(i, &mut belief);
                    asked.size = true;
                }
            }
            (Ask::Has { .. } | Ask::NextTo { .. }, Answer::Yes { .. }) => {
                update(0, &mut belief);
                asked.features.push(ask.clone());
            }
            (Ask::Has { .. } | Ask::NextTo { .. }, Answer::No { .. }) => {
                update(1, &mut belief);
                asked.features.push(ask.clone());
            }
            (_, Answer::MoreDetail { request, .. }) => {
                // Something else: none of the options, and a more detailed description, whose
                // scores join the evidence. A size or a yes-or-no question answered with a
                // description instead is not asked again either.
                match &ask {
                    Ask::Choose { rooms, words, .. } => {
                        update(ask.answers() - 1, &mut belief);
                        asked
                            .rejected
                            .extend(rooms.iter().copied().zip(words.iter().cloned()));
                    }
                    Ask::Kind { types } => {
                        update(ask.answers() - 1, &mut belief);
                        asked.denied_types.extend(types.iter().copied());
                    }
                    Ask::Size => asked.size = true,
                    Ask::Has { .. } | Ask::NextTo { .. } => asked.features.push(ask.clone()),
                    Ask::Describe => {}
                }
                take_description(&mut s, &request, &mut belief, &mut asked)?;
            }
            // A request for the map answered too often, or an answer that does not fit the
            // question: the belief stands, and the next question is chosen again.
            _ => {}
        }
    }
}
