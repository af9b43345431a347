//! Non-finite numbers in JSON. JSON has no NaN or infinity, and `serde_json` writes both as
//! `null`, which it then refuses to read back into an `f64` — so a result the program wrote
//! could not be read by the program. Fields tagged `#[serde(with = "crate::io::float")]` write
//! a non-finite value as the string `"NaN"`, `"inf"` or `"-inf"` and read those strings, and
//! the legacy `null`, back as NaN (or ±∞). Finite values are written exactly as a plain `f64`
//! would be, byte for byte, so files without a non-finite number do not change.
//!
//! The same attribute works on `f64`, `Option<f64>`, `Vec<f64>`, small arrays, pairs and maps
//! of them (see [`Floats`]). In an `Option<f64>`, `null` stays `None`.

use serde::de::{self, Deserializer, Visitor};
use serde::{Deserialize, Serialize, Serializer};
use std::collections::BTreeMap;

/// One `f64` as written to JSON.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct F(pub f64);

impl Serialize for F {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let x = self.0;
        if x.is_finite() {
            s.serialize_f64(x)
        } else if x.is_nan() {
            s.serialize_str("NaN")
        } else if x > 0.0 {
            s.serialize_str("inf")
        } else {
            s.serialize_str("-inf")
        }
    }
}

struct FVisitor;

impl Visitor<'_> for FVisitor {
    type Value = F;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a number, \"NaN\", \"inf\", \"-inf\" or null")
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<F, E> {
        Ok(F(v))
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<F, E> {
        Ok(F(v as f64))
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<F, E> {
        Ok(F(v as f64))
    }
    fn visit_str<E: de::Error>(self, v: &str) -> Result<F, E> {
        match v {
            "NaN" => Ok(F(f64::NAN)),
            "inf" => Ok(F(f64::INFINITY)),
            "-inf" => Ok(F(f64::NEG_INFINITY)),
            other => Err(E::invalid_value(de::Unexpected::Str(other), &self)),
        }
    }
    /// Files written before non-finite numbers were spelled out hold `null` for them.
    fn visit_unit<E: de::Error>(self) -> Result<F, E> {
        Ok(F(f64::NAN))
    }
}

impl<'de> Deserialize<'de> for F {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<F, D::Error> {
        d.deserialize_any(FVisitor)
    }
}

/// A type made of `f64`s that [`serialize`] and [`deserialize`] can carry.
pub trait Floats: Sized {
    /// The same shape with every `f64` as an [`F`].
    type Repr: Serialize + for<'de> Deserialize<'de>;
    fn to_repr(&self) -> Self::Repr;
    fn from_repr(r: Self::Repr) -> Self;
}

impl Floats for f64 {
    type Repr = F;
    fn to_repr(&self) -> F {
        F(*self)
    }
    fn from_repr(r: F) -> f64 {
        r.0
    }
}

impl<T: Floats> Floats for Option<T> {
    type Repr = Option<T::Repr>;
    fn to_repr(&self) -> Self::Repr {
        self.as_ref().map(T::to_repr)
    }
    fn from_repr(r: Self::Repr) -> Self {
        r.map(T::from_repr)
    }
}

impl<T: Floats> Floats for Vec<T> {
    type Repr = Vec<T::Repr>;
    fn to_repr(&self) -> Self::Repr {
        self.iter().map(T::to_repr).collect()
    }
    fn from_repr(r: Self::Repr) -> Self {
        r.into_iter().map(T::from_repr).collect()
    }
}

impl<T: Floats> Floats for (T, T) {
    type Repr = (T::Repr, T::Repr);
    fn to_repr(&self) -> Self::Repr {
        (self.0.to_repr(), self.1.to_repr())
    }
    fn from_repr(r: Self::Repr) -> Self {
        (T::from_repr(r.0), T::from_repr(r.1))
    }
}

impl<T: Floats> Floats for BTreeMap<String, T> {
    type Repr = BTreeMap<String, T::Repr>;
    fn to_repr(&self) -> Self::Repr {
        self.iter().map(|(k, v)| (k.clone(), v.to_repr())).collect()
    }
    fn from_repr(r: Self::Repr) -> Self {
        r.into_iter().map(|(k, v)| (k, T::from_repr(v))).collect()
    }
}

/// Fixed-size arrays (serde implements them length by length, so do we).
macro_rules! arrays {
    ($($n:literal)*) => {$(
        impl<T: Floats + Copy> Floats for [T; $n]
        where
            [T::Repr; $n]: Serialize + for<'de> Deserialize<'de>,
        {
            type Repr = [T::Repr; $n];
            fn to_repr(&self) -> Self::Repr {
                self.map(|x| x.to_repr())
            }
            fn from_repr(r: Self::Repr) -> Self {
                r.map(T::from_repr)
            }
        }
    )*};
}
arrays!(2 3 4);

/// `#[serde(with = "crate::io::float")]`: write.
pub fn serialize<T: Floats, S: Serializer>(v: &T, s: S) -> Result<S::Ok, S::Error> {
    v.to_repr().serialize(s)
}

/// `#[serde(with = "crate::io::float")]`: read.
pub fn deserialize<'de, T: Floats, D: Deserializer<'de>>(d: D) -> Result<T, D::Error> {
    T::Repr::deserialize(d).map(T::from_repr)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Serialize, Deserialize)]
    struct All {
        #[serde(with = "super")]
        a: f64,
        #[serde(with = "super")]
        b: Option<f64>,
        #[serde(with = "super")]
        c: Vec<f64>,
        #[serde(with = "super")]
        d: [f64; 3],
        #[serde(with = "super")]
        e: Option<(f64, f64)>,
        #[serde(with = "super")]
        m: BTreeMap<String, f64>,
        #[serde(with = "super")]
        p: [[f64; 2]; 2],
    }

    #[derive(Serialize)]
    struct Plain {
        a: f64,
        b: Option<f64>,
        c: Vec<f64>,
        d: [f64; 3],
        e: Option<(f64, f64)>,
        m: BTreeMap<String, f64>,
        p: [[f64; 2]; 2],
    }

    #[test]
    fn finite_values_are_written_exactly_as_plain_f64() {
        let m: BTreeMap<String, f64> = [("x".to_string(), 0.1 + 0.2)].into();
        let (a, c, d, p) =
            (1.0 / 3.0, vec![150000.0, -2.5e-17], [1e300, 0.0, -0.0], [[7.0, 1e-7], [3.0, 4.5]]);
        let ours =
            All { a, b: Some(2.169320341729921), c: c.clone(), d, e: Some((0.5, 4.0)), m: m.clone(), p };
        let plain = Plain { a, b: Some(2.169320341729921), c, d, e: Some((0.5, 4.0)), m, p };
        let text = serde_json::to_string_pretty(&ours).unwrap();
        assert_eq!(text, serde_json::to_string_pretty(&plain).unwrap());
        let back: All = serde_json::from_str(&text).unwrap();
        assert_eq!(serde_json::to_string_pretty(&back).unwrap(), text);
        assert_eq!(back.a.to_bits(), a.to_bits());
    }

    #[test]
    fn non_finite_values_round_trip_and_legacy_null_reads_as_nan() {
        let v = All {
            a: f64::NAN,
            b: Some(f64::INFINITY),
            c: vec![f64::NEG_INFINITY, 1.0],
            d: [f64::NAN, 2.0, f64::INFINITY],
            e: Some((f64::NAN, 1.0)),
            m: [("r".to_string(), f64::NAN)].into(),
            p: [[f64::NAN, 0.0], [1.0, f64::NEG_INFINITY]],
        };
        let text = serde_json::to_string(&v).unwrap();
        assert!(text.contains(r#""a":"NaN""#) && text.contains(r#""b":"inf""#) && text.contains(r#""-inf""#));
        let back: All = serde_json::from_str(&text).unwrap();
        assert!(back.a.is_nan() && back.b == Some(f64::INFINITY) && back.c[0] == f64::NEG_INFINITY);
        assert!(back.d[0].is_nan() && back.e.unwrap().0.is_nan() && back.m["r"].is_nan());
        assert_eq!(serde_json::to_string(&back).unwrap(), text);
        // What serde_json wrote before this module: null for a NaN; an absent option stays None.
        let legacy =
            r#"{"a":null,"b":null,"c":[null,1],"d":[null,2,3],"e":null,"m":{"r":null},"p":[[null,0],[1,2]]}"#;
        let old: All = serde_json::from_str(legacy).unwrap();
        assert!(old.a.is_nan() && old.b.is_none() && old.c[0].is_nan() && old.c[1] == 1.0 && old.e.is_none());
        assert!(serde_json::from_str::<All>(&legacy.replace(r#""a":null"#, r#""a":"nan?""#)).is_err());
    }
}
