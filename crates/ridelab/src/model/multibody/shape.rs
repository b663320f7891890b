//! The multibody file's values that are "a string or an object/array": a spring's end
//! (`"ground"` or a body point), an axis (a direction or a rotation name) and a contact's track
//! (`left`, `right` or a lateral position). Hand-written serde so errors say what is allowed.

use std::fmt;

use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::ser::Serializer;
use serde::{Deserialize, Serialize};

/// One end of a spring or actuator.
#[derive(Debug, Clone, PartialEq)]
pub enum End {
    /// Fixed in space (`"ground"`).
    Ground,
    /// A point of a body (`{"body": "chassis", "at_m": [x, y, z]}`; `at_m` defaults to its cg).
    Body {
        /// The body's name.
        body: String,
        /// The point, m.
        at_m: Option<[f64; 3]>,
    },
}

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct BodyPoint {
    body: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    at_m: Option<[f64; 3]>,
}

impl<'de> Deserialize<'de> for End {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = End;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("\"ground\" or an object {\"body\": name, \"at_m\": [x, y, z]}")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<End, E> {
                if s == "ground" {
                    Ok(End::Ground)
                } else {
                    Err(E::invalid_value(de::Unexpected::Str(s), &self))
                }
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<End, A::Error> {
                let p = BodyPoint::deserialize(de::value::MapAccessDeserializer::new(map))?;
                Ok(End::Body {
                    body: p.body,
                    at_m: p.at_m,
                })
            }
        }
        d.deserialize_any(V)
    }
}

impl Serialize for End {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            End::Ground => s.serialize_str("ground"),
            End::Body { body, at_m } => BodyPoint {
                body: body.clone(),
                at_m: *at_m,
            }
            .serialize(s),
        }
    }
}

/// A body rotation axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Rotation {
    /// About x.
    Roll,
    /// About y.
    Pitch,
    /// About z.
    Yaw,
}

impl Rotation {
    /// The unit vector it turns about.
    pub fn unit(self) -> [f64; 3] {
        match self {
            Rotation::Roll => [1.0, 0.0, 0.0],
            Rotation::Pitch => [0.0, 1.0, 0.0],
            Rotation::Yaw => [0.0, 0.0, 1.0],
        }
    }

    /// `roll`, `pitch` or `yaw`.
    pub fn name(self) -> &'static str {
        match self {
            Rotation::Roll => "roll",
            Rotation::Pitch => "pitch",
            Rotation::Yaw => "yaw",
        }
    }
}

/// A direction `[x, y, z]` (normalised when used) or a rotation axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Axis {
    /// Translation along this direction.
    Direction([f64; 3]),
    /// Rotation about a body axis (torsional springs, angle outputs, moment actuators).
    Rotation(Rotation),
}

impl Axis {
    /// +z, the default.
    pub fn z() -> Axis {
        Axis::Direction([0.0, 0.0, 1.0])
    }
}

impl<'de> Deserialize<'de> for Axis {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Axis;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a direction [x, y, z] or \"roll\", \"pitch\" or \"yaw\"")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<Axis, E> {
                match s {
                    "roll" => Ok(Axis::Rotation(Rotation::Roll)),
                    "pitch" => Ok(Axis::Rotation(Rotation::Pitch)),
                    "yaw" => Ok(Axis::Rotation(Rotation::Yaw)),
                    _ => Err(E::invalid_value(de::Unexpected::Str(s), &self)),
                }
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Axis, A::Error> {
                let v = <[f64; 3]>::deserialize(de::value::SeqAccessDeserializer::new(seq))?;
                Ok(Axis::Direction(v))
            }
        }
        d.deserialize_any(V)
    }
}

impl Serialize for Axis {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Axis::Direction(v) => v.serialize(s),
            Axis::Rotation(r) => r.serialize(s),
        }
    }
}

/// Which track of the road a contact runs on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Track {
    /// The left wheel track.
    Left,
    /// The right wheel track.
    Right,
    /// A lateral position, m (y, + = left).
    At(f64),
}

impl<'de> Deserialize<'de> for Track {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Track;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("\"left\", \"right\" or a lateral position in m")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<Track, E> {
                match s {
                    "left" => Ok(Track::Left),
                    "right" => Ok(Track::Right),
                    _ => Err(E::invalid_value(de::Unexpected::Str(s), &self)),
                }
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Track, E> {
                Ok(Track::At(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Track, E> {
                Ok(Track::At(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Track, E> {
                Ok(Track::At(v as f64))
            }
        }
        d.deserialize_any(V)
    }
}

impl Serialize for Track {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Track::Left => s.serialize_str("left"),
            Track::Right => s.serialize_str("right"),
            Track::At(y) => s.serialize_f64(*y),
        }
    }
}
