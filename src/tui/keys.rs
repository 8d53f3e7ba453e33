//! Every user intent, and the one key table that both dispatches keys and writes the help
//! overlay and the status-bar hints.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

/// What the user can ask for. Each variant is one row group of the help overlay;
/// `Intent::iter()` walks them all, so tests cover a new one without being told.
#[derive(Debug, Clone, Copy, PartialEq, Eq, strum::EnumIter)]
pub enum Intent {
    /// Turn the teacher's attention on or off (the learner only trusts labels while attending;
    /// AMPS restricts its choices differently with and without it).
    ToggleAttention,
    /// Label the step just taken as good (+1). Turns attention on if it was off.
    LabelGood,
    /// Label the step just taken as bad (−1). Turns attention on if it was off.
    LabelBad,
    /// Take back the most recent label (teaching only; recorded, so `--verify` agrees).
    Undo,
    /// Pause or resume stepping (replay: play or pause).
    TogglePause,
    /// Take exactly one step (replay: show the next recorded step). Pauses first.
    StepOnce,
    /// Halve the step rate.
    Slower,
    /// Double the step rate.
    Faster,
    /// Let the oracle label every attended step instead of the keys (teaching only).
    ToggleOracleAssist,
    /// Stop the arm now; the move in progress fails and the learner waits.
    StopArm,
    /// After a fault or a stop: clear it, put the cup back at the start and restart the episode.
    Recover,
    /// Show or hide the per-cell overlay (greedy action, feedback balance δ, A_good marks).
    ToggleOverlay,
    /// Replay: show the step before this one (pauses first).
    StepBack,
    /// Replay: jump to the first step of the previous episode.
    PreviousEpisode,
    /// Replay: jump to the first step of the next episode.
    NextEpisode,
    /// Replay: open the "go to episode" prompt (digits, Enter jumps, Esc cancels).
    GoToEpisode,
    /// Replay: jump to the first recorded step.
    FirstStep,
    /// Replay: jump to the last recorded step.
    LastStep,
    /// Show or hide this help.
    ToggleHelp,
    /// Close the help or a prompt (with none open it only says that `q` quits).
    Close,
    /// Quit (a live session's file is finalised). A session with labels asks once first.
    Quit,
    /// Quit at once, whatever is open (the file is finalised).
    QuitNow,
}

/// Where a binding applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scope {
    /// Every console.
    Always,
    /// A live session (teaching or autoplay): what changes the session or the arm.
    Live,
    /// Live teaching only.
    Teach,
    /// Replay only: moving through a recorded file.
    Replay,
    /// The operator's live consoles, not the participant's: the learner's internals.
    Operator,
    /// The operator's teaching console only (not the participant's).
    TeachOperator,
}

/// The console a key is pressed in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Console {
    Teach,
    /// `teach --participant`: teaching without the learner's internals or the operator's
    /// tools (the oracle, the overlay).
    Participant,
    Autoplay,
    Replay,
    /// A study participant (`study run`): only the label keys are theirs (attention is
    /// measured, the pace is the condition's); the experimenter's keys are Ctrl+letters
    /// ([`EXPERIMENTER_KEYS`]), never shown.
    Study,
}

impl Console {
    /// Whether a binding of `scope` applies in this console.
    pub fn has(self, scope: Scope) -> bool {
        use Console::*;
        match scope {
            Scope::Always => self != Study,
            Scope::Live => !matches!(self, Replay | Study),
            Scope::Teach => matches!(self, Teach | Participant | Study),
            Scope::Replay => self == Replay,
            Scope::Operator => matches!(self, Teach | Autoplay),
            Scope::TeachOperator => self == Teach,
        }
    }
}

impl From<crate::live::Mode> for Console {
    fn from(mode: crate::live::Mode) -> Console {
        match mode {
            crate::live::Mode::Teach => Console::Teach,
            crate::live::Mode::Autoplay => Console::Autoplay,
        }
    }
}

/// One row of the key table.
#[derive(Debug, Clone, Copy)]
pub struct Binding {
    /// The keys, as (code, required modifiers).
    pub keys: &'static [(KeyCode, KeyModifiers)],
    /// How the keys are written in help and hints.
    pub label: &'static str,
    pub intent: Intent,
    pub scope: Scope,
    /// A few words for the status-bar hint.
    pub hint: &'static str,
    /// The help overlay's description.
    pub help: &'static str,
}

const NONE: KeyModifiers = KeyModifiers::NONE;
const CTRL: KeyModifiers = KeyModifiers::CONTROL;

/// The key table. Dispatch, the help overlay and the hints all read it.
pub const KEYS: &[Binding] = &[
    Binding {
        keys: &[(KeyCode::Char('a'), NONE)],
        label: "a",
        intent: Intent::ToggleAttention,
        scope: Scope::Live,
        hint: "attention",
        help: "toggle the teacher's attention",
    },
    Binding {
        keys: &[(KeyCode::Char('+'), NONE), (KeyCode::Char('='), NONE)],
        label: "+ =",
        intent: Intent::LabelGood,
        scope: Scope::Teach,
        hint: "good",
        help: "good: +1 for the move the +/- → line names",
    },
    Binding {
        keys: &[(KeyCode::Char('-'), NONE)],
        label: "-",
        intent: Intent::LabelBad,
        scope: Scope::Teach,
        hint: "bad",
        help: "bad: -1 for the move the +/- → line names",
    },
    Binding {
        keys: &[(KeyCode::Char('u'), NONE)],
        label: "u",
        intent: Intent::Undo,
        scope: Scope::Teach,
        hint: "undo",
        help: "undo: take back the most recent label",
    },
    Binding {
        keys: &[(KeyCode::Char(' '), NONE), (KeyCode::Char('p'), NONE)],
        label: "space p",
        intent: Intent::TogglePause,
        scope: Scope::Always,
        hint: "run/pause",
        help: "pause / run",
    },
    Binding {
        keys: &[(KeyCode::Char('.'), NONE), (KeyCode::Char('n'), NONE)],
        label: ". n",
        intent: Intent::StepOnce,
        scope: Scope::Always,
        hint: "step",
        help: "one step (pauses first)",
    },
    Binding {
        keys: &[
            (KeyCode::Char('<'), NONE),
            (KeyCode::Left, NONE),
            (KeyCode::Char('h'), NONE),
        ],
        label: "< ← h",
        intent: Intent::Slower,
        scope: Scope::Always,
        hint: "slower",
        help: "slower (half the step rate)",
    },
    Binding {
        keys: &[
            (KeyCode::Char('>'), NONE),
            (KeyCode::Right, NONE),
            (KeyCode::Char('l'), NONE),
        ],
        label: "> → l",
        intent: Intent::Faster,
        scope: Scope::Always,
        hint: "faster",
        help: "faster (double the step rate)",
    },
    Binding {
        keys: &[(KeyCode::Char('o'), NONE)],
        label: "o",
        intent: Intent::ToggleOracleAssist,
        scope: Scope::TeachOperator,
        hint: "oracle",
        help: "let the oracle label while attending (toggle)",
    },
    Binding {
        keys: &[(KeyCode::Char('x'), NONE)],
        label: "x",
        intent: Intent::StopArm,
        scope: Scope::Live,
        hint: "stop arm",
        help: "stop the arm now (r resumes the episode where it stopped)",
    },
    Binding {
        keys: &[(KeyCode::Char('r'), NONE)],
        label: "r",
        intent: Intent::Recover,
        scope: Scope::Live,
        hint: "recover",
        help: "after a fault: clear it and restart the episode; after x: resume",
    },
    Binding {
        keys: &[(KeyCode::Char('v'), NONE)],
        label: "v",
        intent: Intent::ToggleOverlay,
        scope: Scope::Operator,
        hint: "overlay",
        help: "per-cell overlay: the likeliest action, δ, A_good marks",
    },
    Binding {
        keys: &[(KeyCode::Char(','), NONE), (KeyCode::Char('b'), NONE)],
        label: ", b",
        intent: Intent::StepBack,
        scope: Scope::Replay,
        hint: "back",
        help: "one step back (pauses first)",
    },
    Binding {
        keys: &[
            (KeyCode::Char('['), NONE),
            (KeyCode::Up, NONE),
            (KeyCode::Char('k'), NONE),
        ],
        label: "[ ↑ k",
        intent: Intent::PreviousEpisode,
        scope: Scope::Replay,
        hint: "prev ep",
        help: "previous episode (its first step)",
    },
    Binding {
        keys: &[
            (KeyCode::Char(']'), NONE),
            (KeyCode::Down, NONE),
            (KeyCode::Char('j'), NONE),
        ],
        label: "] ↓ j",
        intent: Intent::NextEpisode,
        scope: Scope::Replay,
        hint: "next ep",
        help: "next episode (its first step)",
    },
    Binding {
        keys: &[(KeyCode::Char('g'), NONE)],
        label: "g",
        intent: Intent::GoToEpisode,
        scope: Scope::Replay,
        hint: "go to ep",
        help: "go to episode N: g, the number, Enter (Esc cancels)",
    },
    Binding {
        keys: &[(KeyCode::Home, NONE)],
        label: "Home",
        intent: Intent::FirstStep,
        scope: Scope::Replay,
        hint: "first",
        help: "the first step",
    },
    Binding {
        keys: &[(KeyCode::End, NONE)],
        label: "End",
        intent: Intent::LastStep,
        scope: Scope::Replay,
        hint: "last",
        help: "the last step",
    },
    Binding {
        keys: &[(KeyCode::Char('?'), NONE), (KeyCode::F(1), NONE)],
        label: "? F1",
        intent: Intent::ToggleHelp,
        scope: Scope::Always,
        hint: "help",
        help: "this help",
    },
    Binding {
        keys: &[(KeyCode::Esc, NONE)],
        label: "Esc",
        intent: Intent::Close,
        scope: Scope::Always,
        hint: "close",
        help: "close this help or a prompt (q quits)",
    },
    Binding {
        keys: &[(KeyCode::Char('q'), NONE)],
        label: "q",
        intent: Intent::Quit,
        scope: Scope::Always,
        hint: "quit",
        help: "quit; with labels given it asks once (q or y again quits)",
    },
    Binding {
        keys: &[(KeyCode::Char('c'), CTRL)],
        label: "^C",
        intent: Intent::QuitNow,
        scope: Scope::Always,
        hint: "quit now",
        help: "quit at once (the session file is finalised)",
    },
];

/// What a study's experimenter can do, from the participant's keyboard, unseen by them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, strum::EnumIter)]
pub enum Experimenter {
    /// Pause the study, or go on: its clock stands still, the participant's screen says paused.
    Pause,
    /// End the condition under way here (its session is kept, marked skipped).
    Skip,
    /// Clear an arm fault (the episode restarts) or resume after a stop.
    Recover,
    /// Stop the study now; `--resume` goes on later.
    Abort,
}

/// The experimenter's keys in a study (Ctrl + the letter), for the docs and the dispatch.
pub const EXPERIMENTER_KEYS: &[(char, Experimenter, &str)] = &[
    ('p', Experimenter::Pause, "pause the study / go on"),
    ('n', Experimenter::Skip, "skip the rest of this condition"),
    (
        'r',
        Experimenter::Recover,
        "recover the arm after a fault or a stop",
    ),
    (
        'c',
        Experimenter::Abort,
        "stop the study now (--resume goes on)",
    ),
];

/// The binding of a key press in a console, if any. Shift is ignored so that `+`, `<`, `>`,
/// `?` work on every layout.
pub fn lookup(key: KeyEvent, console: Console) -> Option<&'static Binding> {
    let mods = key.modifiers - KeyModifiers::SHIFT;
    let code = match key.code {
        KeyCode::Char(c) if mods.contains(KeyModifiers::CONTROL) => {
            KeyCode::Char(c.to_ascii_lowercase())
        }
        other => other,
    };
    KEYS.iter()
        .find(|b| console.has(b.scope) && b.keys.iter().any(|&(k, m)| k == code && m == mods))
}

/// The intent of a key press.
pub fn intent_for(key: KeyEvent, console: Console) -> Option<Intent> {
    lookup(key, console).map(|b| b.intent)
}

/// A key press as a console reads it. Terminal keys become this at the edge (here), so the
/// console's state never sees a terminal type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Press {
    /// What the key table binds the key to in this console.
    Intent(Intent),
    /// An unbound character, for a prompt's digits or the quit question's `y`.
    Char(char),
    /// Enter, Backspace: a prompt's keys (unbound in the table).
    Enter,
    Backspace,
    /// Unbound arrows and page keys: they scroll the help.
    Up,
    Down,
    /// Unbound arrows: a study's rating scale.
    Left,
    Right,
    PageUp,
    PageDown,
    /// A study experimenter's key.
    Experimenter(Experimenter),
    /// Any other key: it answers a question ("any other key goes on") and does nothing else.
    Other,
}

/// The press a terminal key is in `console`: its binding first, else the text key it is.
pub fn press_for(key: KeyEvent, console: Console) -> Press {
    if console == Console::Study
        && key.modifiers.contains(KeyModifiers::CONTROL)
        && let KeyCode::Char(c) = key.code
        && let Some((_, e, _)) = EXPERIMENTER_KEYS
            .iter()
            .find(|(k, _, _)| *k == c.to_ascii_lowercase())
    {
        return Press::Experimenter(*e);
    }
    if let Some(intent) = intent_for(key, console) {
        return Press::Intent(intent);
    }
    match key.code {
        KeyCode::Char(c) if !key.modifiers.contains(KeyModifiers::CONTROL) => Press::Char(c),
        KeyCode::Enter => Press::Enter,
        KeyCode::Backspace => Press::Backspace,
        KeyCode::Up => Press::Up,
        KeyCode::Down => Press::Down,
        KeyCode::Left => Press::Left,
        KeyCode::Right => Press::Right,
        KeyCode::PageUp => Press::PageUp,
        KeyCode::PageDown => Press::PageDown,
        _ => Press::Other,
    }
}

/// A binding's help text in `console`: a replay changes no file and asks nothing, so its
/// quit keys say only that.
pub fn help_text(b: &Binding, console: Console) -> &'static str {
    match (b.intent, console) {
        (Intent::Close, Console::Replay) => "close this help or the go-to prompt (q quits)",
        (Intent::Quit, Console::Replay) => "quit (a replay changes nothing)",
        (Intent::QuitNow, Console::Replay) => "quit at once",
        _ => b.help,
    }
}

/// The first key of a binding as the hint shows it.
pub fn short_key(b: &Binding) -> &'static str {
    b.label.split(' ').next().unwrap_or(b.label)
}

/// The binding of an intent (for hints).
pub fn binding(intent: Intent) -> &'static Binding {
    KEYS.iter()
        .find(|b| b.intent == intent)
        .expect("every intent has a binding")
}
