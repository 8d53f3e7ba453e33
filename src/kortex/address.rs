//! Where a real Gen3 is and who logs in: `kortex://[USER@]HOST[:PORT]` and the password's
//! environment variable.

use super::DEFAULT_PORT;
use std::fmt;
use std::str::FromStr;

/// The environment variable the password is read from.
pub const PASSWORD_ENV: &str = "KORTEX_PASSWORD";
pub const DEFAULT_USER: &str = "admin";

/// The password from `KORTEX_PASSWORD`, if set (otherwise the UI prompts for it).
pub fn password_from_env() -> Option<String> {
    std::env::var(PASSWORD_ENV).ok()
}

/// Where the robot is: `kortex://[USER@]HOST[:PORT]`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct KortexAddress {
    pub username: String,
    pub host: String,
    pub port: u16,
}

/// A malformed `kortex://` address.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum AddressError {
    #[error("`{0}` is not a Kortex address: expected kortex://[USER@]HOST[:PORT]")]
    Scheme(String),
    #[error("`{0}` names no host")]
    NoHost(String),
    #[error("`{0}` names an empty user")]
    EmptyUser(String),
    #[error("`{port}` in `{address}` is not a port number")]
    Port { address: String, port: String },
}

impl FromStr for KortexAddress {
    type Err = AddressError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let rest = s
            .strip_prefix("kortex://")
            .ok_or_else(|| AddressError::Scheme(s.to_owned()))?;
        let rest = rest.strip_suffix('/').unwrap_or(rest);
        let (username, hostport) = match rest.rsplit_once('@') {
            Some(("", _)) => return Err(AddressError::EmptyUser(s.to_owned())),
            Some((user, hp)) => (user.to_owned(), hp),
            None => (DEFAULT_USER.to_owned(), rest),
        };
        // `[v6]:port`, `[v6]`, `host:port` or `host`.
        let (host, port) = if let Some(v6) = hostport.strip_prefix('[') {
            match v6.split_once(']') {
                Some((h, "")) => (h, None),
                Some((h, p)) => match p.strip_prefix(':') {
                    Some(p) => (h, Some(p)),
                    None => return Err(AddressError::Scheme(s.to_owned())),
                },
                None => return Err(AddressError::Scheme(s.to_owned())),
            }
        } else {
            match hostport.rsplit_once(':') {
                Some((h, p)) => (h, Some(p)),
                None => (hostport, None),
            }
        };
        if host.is_empty() || host.contains('/') {
            return Err(AddressError::NoHost(s.to_owned()));
        }
        let port = match port {
            None => DEFAULT_PORT,
            Some(p) => {
                p.parse::<u16>()
                    .ok()
                    .filter(|p| *p != 0)
                    .ok_or_else(|| AddressError::Port {
                        address: s.to_owned(),
                        port: p.to_owned(),
                    })?
            }
        };
        Ok(KortexAddress {
            username,
            host: host.to_owned(),
            port,
        })
    }
}

impl fmt::Display for KortexAddress {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.host.contains(':') {
            write!(
                f,
                "kortex://{}@[{}]:{}",
                self.username, self.host, self.port
            )
        } else {
            write!(f, "kortex://{}@{}:{}", self.username, self.host, self.port)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_addresses() {
        let a: KortexAddress = "kortex://192.168.1.10".parse().unwrap();
        assert_eq!(
            (a.username.as_str(), a.host.as_str(), a.port),
            ("admin", "192.168.1.10", 10000)
        );
        let a: KortexAddress = "kortex://op@robot.lab:10100".parse().unwrap();
        assert_eq!(
            (a.username.as_str(), a.host.as_str(), a.port),
            ("op", "robot.lab", 10100)
        );
        let a: KortexAddress = "kortex://[::1]:9".parse().unwrap();
        assert_eq!((a.host.as_str(), a.port), ("::1", 9));
        assert_eq!(a.to_string(), "kortex://admin@[::1]:9");
        assert!(matches!(
            "tcp://x".parse::<KortexAddress>(),
            Err(AddressError::Scheme(_))
        ));
        assert!(matches!(
            "kortex://".parse::<KortexAddress>(),
            Err(AddressError::NoHost(_))
        ));
        assert!(matches!(
            "kortex://@h".parse::<KortexAddress>(),
            Err(AddressError::EmptyUser(_))
        ));
        assert!(matches!(
            "kortex://h:99999".parse::<KortexAddress>(),
            Err(AddressError::Port { .. })
        ));
    }
}
