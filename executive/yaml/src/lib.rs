//! YAML for files people write by hand: mission trees, test doubles, simulator scenes.
//!
//! The text is parsed by `saphyr-parser`, a maintained YAML 1.2 parser, whose event stream
//! carries a position per event. This crate turns those events into nodes that keep their line
//! and column ([`read`]), without recursion (the events are read in a loop with an explicit
//! stack, so a 200,000-deep sequence is an error, not a stack overflow), and adds what the parser
//! leaves to its users:
//!
//! - **aliases** expanded (`*name` is the anchored node), with a bound on how many nodes aliases
//!   may add, against alias bombs;
//! - **merge keys** (`<<: *defaults`), the YAML 1.1 habit users expect;
//! - **duplicate keys** reported, every one, with where the first was;
//! - **the core schema**'s scalars ([`resolve`]): `0o17`, `0x1f`, `.inf`, `.nan` are numbers,
//!   `yes` is text (and a boolean given `yes` says so);
//! - **limits** ([`Limits`]) on nesting depth, alias expansion and file size, each with an error
//!   that names it;
//! - **serde**: an owned [`YamlValue`] that remembers positions and deserializes into any Rust
//!   type, with the line and column of the innermost node in the error ([`from_str`]).
//!
//! No recursion anywhere in this crate is deeper than [`Limits::max_depth`].

#![warn(missing_docs)]

mod de;
mod error;
mod file;
mod limits;
mod node;
mod read;
mod schema;
mod value;

pub use de::from_value;
pub use error::Error;
pub use file::{FileError, read_file};
pub use limits::Limits;
pub use node::{Arena, Kind, Yaml};
pub use read::{Read, read};
pub use schema::{Resolved, is_yaml11_bool, resolve};
pub use value::{YamlNode, YamlValue};

/// Reads YAML text into `T` (a scene, a configuration): the first problem in the text (syntax,
/// limits, duplicate keys) or in its conversion is the error.
pub fn from_str<T: serde::de::DeserializeOwned>(text: &str, limits: &Limits) -> Result<T, Error> {
    let arena = Arena::for_text(text.len());
    let read = read(text, &arena, limits)?;
    if let Some(p) = read.problems.into_iter().next() {
        return Err(p);
    }
    from_value(&YamlValue::from_yaml(&read.root))
}
