//! Every user intent, and the one key table that both dispatches keys and writes the help
//! overlay and the status-bar hints.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

/// What the user can ask for. Each variant is one row group of the help overlay.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Intent {
    /// Turn the teacher's attention on or off (the learner only trusts labels while attending;
    /// AMPS restricts its choices differently with and without it).
    ToggleAttention,
    /// Label the step just taken as good (+1). Turns attention on if it was off.
    LabelGood,
    /// Label the step just taken as bad (−1). Turns attention on if it was off.
    LabelBad,
    /// Pause or resume stepping.
    TogglePause,
    /// Take exactly one step (pauses first).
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
    /// Show or hide this help.
    ToggleHelp,
    /// Quit (the session file is finalised).
    Quit,
}

/// Where a binding applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scope {
    /// Every mode.
    Always,
    /// Live teaching only.
    Teach,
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
        scope: Scope::Always,
        hint: "attention",
        help: "toggle the teacher's attention",
    },
    Binding {
        keys: &[(KeyCode::Char('+'), NONE), (KeyCode::Char('='), NONE)],
        label: "+ =",
        intent: Intent::LabelGood,
        scope: Scope::Teach,
        hint: "good",
        help: "good: label the step just taken +1 (turns attention on)",
    },
    Binding {
        keys: &[(KeyCode::Char('-'), NONE)],
        label: "-",
        intent: Intent::LabelBad,
        scope: Scope::Teach,
        hint: "bad",
        help: "bad: label the step just taken -1 (turns attention on)",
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
        scope: Scope::Teach,
        hint: "oracle",
        help: "let the oracle label while attending (toggle)",
    },
    Binding {
        keys: &[(KeyCode::Char('x'), NONE)],
        label: "x",
        intent: Intent::StopArm,
        scope: Scope::Always,
        hint: "stop arm",
        help: "stop the arm now",
    },
    Binding {
        keys: &[(KeyCode::Char('r'), NONE)],
        label: "r",
        intent: Intent::Recover,
        scope: Scope::Always,
        hint: "recover",
        help: "recover after a fault: clear it and restart the episode",
    },
    Binding {
        keys: &[(KeyCode::Char('v'), NONE)],
        label: "v",
        intent: Intent::ToggleOverlay,
        scope: Scope::Always,
        hint: "overlay",
        help: "per-cell overlay: greedy action, δ, A_good marks",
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
        keys: &[
            (KeyCode::Char('q'), NONE),
            (KeyCode::Esc, NONE),
            (KeyCode::Char('c'), CTRL),
        ],
        label: "q Esc ^C",
        intent: Intent::Quit,
        scope: Scope::Always,
        hint: "quit",
        help: "quit (the session file is finalised)",
    },
];

/// The binding of a key press in a mode, if any. Shift is ignored so that `+`, `<`, `>`, `?`
/// work on every layout.
pub fn lookup(key: KeyEvent, teaching: bool) -> Option<&'static Binding> {
    let mods = key.modifiers - KeyModifiers::SHIFT;
    let code = match key.code {
        KeyCode::Char(c) if mods.contains(KeyModifiers::CONTROL) => {
            KeyCode::Char(c.to_ascii_lowercase())
        }
        other => other,
    };
    KEYS.iter().find(|b| {
        (teaching || b.scope == Scope::Always)
            && b.keys.iter().any(|&(k, m)| k == code && m == mods)
    })
}

/// The intent of a key press.
pub fn intent_for(key: KeyEvent, teaching: bool) -> Option<Intent> {
    lookup(key, teaching).map(|b| b.intent)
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
