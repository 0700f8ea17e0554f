//! The Table-I test set as a library that scenes name (`from: shower_gel`). The entries live in
//! `data/table1_library.yaml`, compiled into the crate so every binary carries the same objects.

use std::sync::OnceLock;

use serde::{Deserialize, Serialize};

use crate::error::SimError;
use crate::shape::ShapeSpec;

const LIBRARY_YAML: &str = include_str!("../data/table1_library.yaml");

/// One object of the library: its shape and material.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LibraryObject {
    /// The name scenes use (`from: shower_gel`): Table I's name in snake case.
    pub name: String,
    /// The geometry in the object frame (z up, origin at the centre of the bottom face), sized
    /// from Table I's W x H x D.
    pub shape: ShapeSpec,
    /// Mass (kg), an estimate for the material.
    pub mass: f64,
    /// Coulomb friction coefficient against finger pads and the table.
    pub friction: f64,
    /// Near-infrared reflectivity, 0..1.
    pub reflectivity: f64,
    /// Colour for pictures (RGB).
    pub colour: [u8; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LibraryFile {
    objects: Vec<LibraryObject>,
}

/// All 15 objects, in Table I's order.
pub fn table1() -> &'static [LibraryObject] {
    static LIB: OnceLock<Vec<LibraryObject>> = OnceLock::new();
    LIB.get_or_init(|| {
        // The file is part of the crate and checked by the tests; an error here is a build bug.
        rosie_yaml::from_str::<LibraryFile>(LIBRARY_YAML, &rosie_yaml::Limits::default())
            .map(|f| f.objects)
            .unwrap_or_else(|e| panic!("data/table1_library.yaml is broken: {e}"))
    })
}

/// The library object called `name`.
pub fn object(name: &str) -> Option<&'static LibraryObject> {
    table1().iter().find(|o| o.name == name)
}

/// The names of all library objects.
pub fn names() -> Vec<&'static str> {
    table1().iter().map(|o| o.name.as_str()).collect()
}

/// An `UnknownObject` error with a "did you mean" for `name`.
pub(crate) fn unknown(file: &str, place: String, name: &str) -> SimError {
    let best = table1()
        .iter()
        .map(|o| (strsim::levenshtein(&o.name, name), o.name.as_str()))
        .min();
    let suggestion = match best {
        Some((d, n)) if d <= 4 => format!(", did you mean `{n}`?"),
        _ => format!(" (the library has: {})", names().join(", ")),
    };
    SimError::UnknownObject {
        file: file.to_string(),
        place,
        name: name.to_string(),
        suggestion,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fifteen_table1_objects_are_all_there_and_valid() {
        let expected = [
            "tape_roll",
            "white_porcelain_cup",
            "blue_porcelain_cup",
            "coffee_filters_small",
            "paper_towel",
            "coffee_filters_big",
            "assam_tea_box",
            "can_of_peas",
            "soup_box",
            "green_teapot",
            "peppermint_tea_box",
            "shower_gel",
            "iced_tea",
            "cookies",
            "paper_cup",
        ];
        assert_eq!(names(), expected);
        for o in table1() {
            o.shape
                .check()
                .unwrap_or_else(|e| panic!("{}: {e}", o.name));
            assert!(
                o.mass > 0.0 && (0.0..=1.0).contains(&o.reflectivity),
                "{}",
                o.name
            );
        }
    }

    #[test]
    fn the_shower_gel_is_the_slippery_one() {
        let gel = object("shower_gel").unwrap();
        assert!(table1().iter().all(|o| o.friction >= gel.friction));
    }
}
