//! The user's defaults: `$XDG_CONFIG_HOME/amps-lab/config.toml` (else
//! `~/.config/amps-lab/config.toml`). Flags override it; a missing file is no error, a broken
//! one is, naming its line and key.
//!
//! ```toml
//! theme = "light"              # any --theme value
//! speed = 2                    # steps per second, or "max"
//! sessions-dir = "~/amps-sessions"
//! arm = "kortex://admin@192.168.1.10"
//! ```

use super::speed::parse_speed;
use anyhow::Context as _;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Defaults from the user's config file; every field is optional.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct UserConfig {
    pub theme: Option<String>,
    pub speed: Option<f64>,
    pub sessions_dir: Option<PathBuf>,
    pub arm: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
struct ConfigFile {
    theme: Option<String>,
    speed: Option<toml::Spanned<toml::Value>>,
    sessions_dir: Option<String>,
    arm: Option<String>,
}

/// Why the config file cannot be used.
#[derive(Debug, thiserror::Error)]
#[error("config file {}, line {line}{}: {message}", path.display(), key.as_ref().map(|k| format!(", key '{k}'")).unwrap_or_default())]
pub struct ConfigFileError {
    pub path: PathBuf,
    pub line: usize,
    pub key: Option<String>,
    pub message: String,
}

impl UserConfig {
    /// Where the config file is looked for.
    pub fn path() -> Option<PathBuf> {
        let base = std::env::var_os("XDG_CONFIG_HOME")
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
            .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".config")))?;
        Some(base.join("amps-lab").join("config.toml"))
    }

    /// The user's config, or the empty one when there is no file.
    pub fn load() -> anyhow::Result<UserConfig> {
        let Some(path) = Self::path() else {
            return Ok(UserConfig::default());
        };
        match crate::files::read_text(&path, crate::files::MAX_TEXT_FILE) {
            Ok(text) => Ok(Self::parse(&text, &path)?),
            Err(e) if e.is_not_found() => Ok(UserConfig::default()),
            Err(e) => Err(e).with_context(|| format!("cannot read config file {}", path.display())),
        }
    }

    /// Parse config TOML; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<UserConfig, ConfigFileError> {
        let line_of = |offset: usize| text[..offset.min(text.len())].matches('\n').count() + 1;
        let error = |offset: usize, key: Option<&str>, message: String| ConfigFileError {
            path: path.to_owned(),
            line: line_of(offset),
            key: key.map(str::to_owned),
            message,
        };
        let raw: ConfigFile = toml::from_str(text).map_err(|e| {
            let span = e.span().unwrap_or(0..0);
            error(
                span.start,
                key_at(text, span),
                e.message().trim().to_string(),
            )
        })?;
        let speed = match raw.speed {
            None => None,
            Some(v) => {
                let at = v.span().start;
                let text_value = match v.into_inner() {
                    toml::Value::String(s) => s,
                    other => other.to_string(),
                };
                Some(
                    parse_speed(&text_value)
                        .map_err(|message| error(at, Some("speed"), message))?,
                )
            }
        };
        Ok(UserConfig {
            theme: raw.theme,
            speed,
            sessions_dir: raw.sessions_dir.map(|d| expand_home(&d)),
            arm: raw.arm,
        })
    }
}

/// The key an error at `span` is about: the span itself when it is a key (an unknown key),
/// else the key before the `=` on its line (a value of the wrong type, `theme = 3`).
fn key_at(text: &str, span: std::ops::Range<usize>) -> Option<&str> {
    let is_key =
        |k: &&str| !k.is_empty() && k.chars().all(|c| c.is_ascii_alphanumeric() || c == '-');
    let line_start = text.get(..span.start)?.rfind('\n').map_or(0, |i| i + 1);
    let before = text.get(line_start..span.start)?;
    match before.find('=') {
        Some(eq) => Some(before[..eq].trim()).filter(is_key),
        None => text.get(span).filter(is_key),
    }
}

/// `~/x` as the user's home folder; anything else unchanged.
fn expand_home(path: &str) -> PathBuf {
    match (path.strip_prefix("~/"), std::env::var_os("HOME")) {
        (Some(rest), Some(home)) => PathBuf::from(home).join(rest),
        _ => PathBuf::from(path),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<UserConfig, ConfigFileError> {
        UserConfig::parse(text, Path::new("config.toml"))
    }

    #[test]
    fn every_key_is_read() {
        let c = parse("theme = \"light\"\nspeed = 2\nsessions-dir = \"runs\"\narm = \"none\"\n")
            .unwrap();
        assert_eq!(c.theme.as_deref(), Some("light"));
        assert_eq!(c.speed, Some(2.0));
        assert_eq!(c.sessions_dir, Some(PathBuf::from("runs")));
        assert_eq!(c.arm.as_deref(), Some("none"));
        assert_eq!(parse("speed = \"max\"").unwrap().speed, Some(f64::INFINITY));
        assert_eq!(parse("").unwrap(), UserConfig::default());
    }

    #[test]
    fn a_broken_file_names_its_line_and_key() {
        let e = parse("theme = \"light\"\n\nspeeed = 3\n").unwrap_err();
        assert_eq!((e.line, e.key.as_deref()), (3, Some("speeed")), "{e}");
        assert!(
            e.to_string()
                .starts_with("config file config.toml, line 3, key 'speeed'")
        );
        let e = parse("theme = \"light\"\nspeed = -1\n").unwrap_err();
        assert_eq!((e.line, e.key.as_deref()), (2, Some("speed")), "{e}");
        let e = parse("theme = light\n").unwrap_err();
        assert_eq!(e.line, 1, "{e}");
        // A value of the wrong type names its key, not itself as a key.
        let e = parse("speed = 2\ntheme = 3\n").unwrap_err();
        assert_eq!((e.line, e.key.as_deref()), (2, Some("theme")), "{e}");
        assert!(
            e.to_string()
                .contains("key 'theme': invalid type: integer `3`"),
            "{e}"
        );
        let e = parse("arm = [1]\n").unwrap_err();
        assert_eq!(e.key.as_deref(), Some("arm"), "{e}");
    }
}
