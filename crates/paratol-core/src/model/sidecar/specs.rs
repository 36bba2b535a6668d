//! The tolerance file's values that take several forms (a map or a list, a
//! value or a range), with hand-written visitors so that a mistake is reported
//! at its own line and column (serde's untagged enums lose both).

use std::fmt;

use nalgebra::Matrix6;
use serde::de::value::MapAccessDeserializer;
use serde::de::{self, DeserializeSeed, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;

use crate::model::sidecar::values::{
    self as v, read_list, stiffness_row, KindSeed, SCREW, STIFFNESS_DIAGONAL,
};
use crate::model::units::{Kind, Quantity, Sign};

/// `clearance:` in the aligned joint frame (SI, all ≥ 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ClearanceSpec {
    /// Missing components are 0.
    Axisymmetric(AxiClearance),
    /// [RX RY RZ TX TY TZ] half-widths.
    Box([f64; 6]),
}

/// The axisymmetric clearance map.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxiClearance {
    #[serde(default, deserialize_with = "v::nonneg_angle")]
    pub radial_rotation: f64,
    #[serde(default, deserialize_with = "v::nonneg_angle")]
    pub axial_rotation: f64,
    #[serde(default, deserialize_with = "v::nonneg_length")]
    pub radial_translation: f64,
    #[serde(default, deserialize_with = "v::nonneg_length")]
    pub axial_translation: f64,
    /// A ball of translations ‖t‖ ≤ ball, the same in every frame (a ball-in-socket
    /// joint); in place of `radial_translation` and `axial_translation`.
    #[serde(default, deserialize_with = "v::opt_nonneg_length")]
    pub ball: Option<f64>,
}

/// `stiffness:` as written (SI), checked positive (definite).
#[derive(Debug, Clone, PartialEq)]
pub enum StiffnessSpec {
    /// Diagonal in the aligned frame: 3 angular, 3 linear.
    Diagonal([f64; 6]),
    /// diag(rr, rr, ra, tr, tr, ta) in the aligned frame.
    Axisymmetric(AxiStiffness),
    /// Full 6 × 6, rotation first: URDF joint frame (joints) or tip frame (links).
    Matrix(Box<Matrix6<f64>>),
}

/// The axisymmetric stiffness map; every component is required.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxiStiffness {
    #[serde(deserialize_with = "v::pos_angular_stiffness")]
    pub radial_rotation: f64,
    #[serde(deserialize_with = "v::pos_angular_stiffness")]
    pub axial_rotation: f64,
    #[serde(deserialize_with = "v::pos_linear_stiffness")]
    pub radial_translation: f64,
    #[serde(deserialize_with = "v::pos_linear_stiffness")]
    pub axial_translation: f64,
}

/// `geometric_error:` (SI screw, URDF joint frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GeomErrorSpec {
    /// A fixed (measured) screw.
    Fixed([f64; 6]),
    /// Each component drawn in [min, max] (uniformly unless `distribution` says otherwise),
    /// or, under `geometric_errors: {mode: worst}`, free in it.
    Bounds {
        min: [f64; 6],
        max: [f64; 6],
        distribution: Option<crate::model::Distribution>,
    },
}

/// A grid coordinate: one value or an inclusive range (kind checked later).
#[derive(Debug, Clone, PartialEq)]
pub enum GridSpec {
    Value(Quantity),
    Range {
        from: Quantity,
        to: Quantity,
        step: Quantity,
    },
}

/// Symmetric (to 1e-9 relative) with positive eigenvalues.
pub fn check_spd(k: &Matrix6<f64>) -> Result<(), String> {
    let scale = k.amax();
    if (k - k.transpose()).amax() > 1e-9 * scale {
        return Err("the 6 × 6 stiffness is not symmetric".into());
    }
    let eig = nalgebra::SymmetricEigen::new((k + k.transpose()) * 0.5).eigenvalues;
    let (lo, hi) = (eig.min(), eig.max());
    if !(lo > 1e-14 * hi && lo > 0.0) {
        return Err(format!(
            "the 6 × 6 stiffness is not positive definite (smallest eigenvalue {lo:.3e}, largest {hi:.3e})"
        ));
    }
    Ok(())
}

struct ClearanceVisitor;

impl<'de> Visitor<'de> for ClearanceVisitor {
    type Value = ClearanceSpec;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a clearance: {radial_rotation, axial_rotation, radial_translation, axial_translation} or {ball, radial_rotation, axial_rotation} or a list [RX RY RZ TX TY TZ]")
    }
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<ClearanceSpec, A::Error> {
        let a = AxiClearance::deserialize(MapAccessDeserializer::new(map))?;
        if a.ball.is_some() && (a.radial_translation > 0.0 || a.axial_translation > 0.0) {
            return Err(de::Error::custom(
                "give `ball` (a ball of translations, ‖t‖ ≤ ball) or `radial_translation` / \
                 `axial_translation` (a cylinder), not both",
            ));
        }
        Ok(ClearanceSpec::Axisymmetric(a))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<ClearanceSpec, A::Error> {
        read_list(&mut seq, &SCREW, Sign::NonNegative, "[RX RY RZ TX TY TZ]")
            .map(ClearanceSpec::Box)
    }
}

impl<'de> Deserialize<'de> for ClearanceSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(ClearanceVisitor)
    }
}

/// One entry of a stiffness list: a diagonal value or a matrix row.
enum StiffEntry {
    Value(f64),
    Row([f64; 6]),
}

struct StiffEntrySeed(usize);

impl<'de> DeserializeSeed<'de> for StiffEntrySeed {
    type Value = StiffEntry;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<StiffEntry, D::Error> {
        d.deserialize_any(self)
    }
}

impl StiffEntrySeed {
    fn value<E: de::Error>(&self, q: Result<Quantity, String>) -> Result<StiffEntry, E> {
        let seed = KindSeed::new(STIFFNESS_DIAGONAL[self.0.min(5)], Sign::Positive);
        q.and_then(|q| seed.apply(&q))
            .map(StiffEntry::Value)
            .map_err(E::custom)
    }
}

impl<'de> Visitor<'de> for StiffEntrySeed {
    type Value = StiffEntry;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a stiffness value or a row of 6 values")
    }
    fn visit_f64<E: de::Error>(self, x: f64) -> Result<StiffEntry, E> {
        self.value(Quantity::bare(x))
    }
    fn visit_i64<E: de::Error>(self, x: i64) -> Result<StiffEntry, E> {
        self.value(Quantity::bare(x as f64))
    }
    fn visit_u64<E: de::Error>(self, x: u64) -> Result<StiffEntry, E> {
        self.value(Quantity::bare(x as f64))
    }
    fn visit_str<E: de::Error>(self, x: &str) -> Result<StiffEntry, E> {
        self.value(Quantity::parse(x))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<StiffEntry, A::Error> {
        let kinds = stiffness_row(self.0.min(5));
        read_list(&mut seq, &kinds, Sign::Any, "in a row of a 6 × 6 stiffness").map(StiffEntry::Row)
    }
}

struct StiffnessVisitor;

impl<'de> Visitor<'de> for StiffnessVisitor {
    type Value = StiffnessSpec;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a stiffness: a diagonal [6 values], an axisymmetric map or 6 rows of 6 values")
    }
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<StiffnessSpec, A::Error> {
        AxiStiffness::deserialize(MapAccessDeserializer::new(map)).map(StiffnessSpec::Axisymmetric)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<StiffnessSpec, A::Error> {
        let mut entries = Vec::new();
        while let Some(e) = seq.next_element_seed(StiffEntrySeed(entries.len()))? {
            entries.push(e);
        }
        let wrong = || de::Error::custom("expected 6 values (the diagonal) or 6 rows of 6 values");
        if entries.len() != 6 {
            return Err(wrong());
        }
        let mut d = [0.0; 6];
        let mut k = Matrix6::zeros();
        let (mut values, mut rows) = (0, 0);
        for (i, e) in entries.iter().enumerate() {
            match e {
                StiffEntry::Value(x) => (d[i], values) = (*x, values + 1),
                StiffEntry::Row(r) => {
                    k.row_mut(i).copy_from_slice(r);
                    rows += 1;
                }
            }
        }
        match (values, rows) {
            (6, 0) => Ok(StiffnessSpec::Diagonal(d)),
            (0, 6) => check_spd(&k)
                .map(|_| StiffnessSpec::Matrix(Box::new(k)))
                .map_err(de::Error::custom),
            _ => Err(wrong()),
        }
    }
}

impl<'de> Deserialize<'de> for StiffnessSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(StiffnessVisitor)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GeomMap {
    #[serde(default, deserialize_with = "opt_screw")]
    value: Option<[f64; 6]>,
    #[serde(default, deserialize_with = "opt_screw")]
    min: Option<[f64; 6]>,
    #[serde(default, deserialize_with = "opt_screw")]
    max: Option<[f64; 6]>,
    #[serde(default)]
    distribution: Option<crate::model::Distribution>,
}

/// A screw, or `null` for none: a file that `extends:` one with bounds fixes the error
/// with `{min: null, max: null, value: [..]}` (the maps merge key by key), as
/// `worst_robot.yaml` does.
fn opt_screw<'de, D: Deserializer<'de>>(d: D) -> Result<Option<[f64; 6]>, D::Error> {
    struct S;
    impl<'de> Visitor<'de> for S {
        type Value = Option<[f64; 6]>;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("6 values [RX RY RZ TX TY TZ] or null")
        }
        fn visit_none<E: de::Error>(self) -> Result<Self::Value, E> {
            Ok(None)
        }
        fn visit_unit<E: de::Error>(self) -> Result<Self::Value, E> {
            Ok(None)
        }
        fn visit_some<D2: Deserializer<'de>>(self, d: D2) -> Result<Self::Value, D2::Error> {
            v::screw(d).map(Some)
        }
    }
    d.deserialize_option(S)
}

struct GeomVisitor;

impl<'de> Visitor<'de> for GeomVisitor {
    type Value = GeomErrorSpec;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(
            "a geometric error: [RX RY RZ TX TY TZ], {value: [..]} or {min: [..], max: [..]}",
        )
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<GeomErrorSpec, A::Error> {
        read_list(&mut seq, &SCREW, Sign::Any, "[RX RY RZ TX TY TZ]").map(GeomErrorSpec::Fixed)
    }
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<GeomErrorSpec, A::Error> {
        let m = GeomMap::deserialize(MapAccessDeserializer::new(map))?;
        if m.value.is_some() && m.distribution.is_some() {
            return Err(de::Error::custom(
                "`distribution` goes with `min` and `max`; a `value` is a measured error",
            ));
        }
        match (m.value, m.min, m.max) {
            (Some(value), None, None) => Ok(GeomErrorSpec::Fixed(value)),
            (None, Some(min), Some(max)) => {
                if let Some(i) = (0..6).find(|&i| min[i] > max[i]) {
                    return Err(de::Error::custom(format!(
                        "min is above max in component {} ({:e} > {:e})",
                        ["RX", "RY", "RZ", "TX", "TY", "TZ"][i],
                        min[i],
                        max[i]
                    )));
                }
                Ok(GeomErrorSpec::Bounds {
                    min,
                    max,
                    distribution: m.distribution,
                })
            }
            _ => Err(de::Error::custom(
                "give either `value` or both `min` and `max`",
            )),
        }
    }
}

impl<'de> Deserialize<'de> for GeomErrorSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(GeomVisitor)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RangeMap {
    from: Quantity,
    to: Quantity,
    step: Quantity,
}

struct GridVisitor;

impl<'de> Visitor<'de> for GridVisitor {
    type Value = GridSpec;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a value or a range {from, to, step}")
    }
    fn visit_f64<E: de::Error>(self, x: f64) -> Result<GridSpec, E> {
        Quantity::bare(x).map(GridSpec::Value).map_err(E::custom)
    }
    fn visit_i64<E: de::Error>(self, x: i64) -> Result<GridSpec, E> {
        self.visit_f64(x as f64)
    }
    fn visit_u64<E: de::Error>(self, x: u64) -> Result<GridSpec, E> {
        self.visit_f64(x as f64)
    }
    fn visit_str<E: de::Error>(self, x: &str) -> Result<GridSpec, E> {
        Quantity::parse(x).map(GridSpec::Value).map_err(E::custom)
    }
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<GridSpec, A::Error> {
        let r = RangeMap::deserialize(MapAccessDeserializer::new(map))?;
        Ok(GridSpec::Range {
            from: r.from,
            to: r.to,
            step: r.step,
        })
    }
}

impl<'de> Deserialize<'de> for GridSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(GridVisitor)
    }
}

/// `requirements: {assemble: …}`: a fraction of the reachable grid (`everywhere` = 1),
/// or `every_robot` (every robot of the geometric-error box assembles at every pose,
/// mode `worst`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AssembleSpec {
    Fraction(f64),
    EveryRobot,
}

/// `assemble: everywhere` (= 1), `every_robot`, or a fraction in (0, 1].
pub fn assemble<'de, D: Deserializer<'de>>(d: D) -> Result<Option<AssembleSpec>, D::Error> {
    struct A;
    impl<'de> Visitor<'de> for A {
        type Value = AssembleSpec;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("`everywhere`, `every_robot` or a fraction in (0, 1]")
        }
        fn visit_f64<E: de::Error>(self, x: f64) -> Result<AssembleSpec, E> {
            if x > 0.0 && x <= 1.0 {
                Ok(AssembleSpec::Fraction(x))
            } else {
                Err(E::custom(format!(
                    "assemble: {x} is not in (0, 1]; use `everywhere` or a fraction such as 0.9"
                )))
            }
        }
        fn visit_i64<E: de::Error>(self, x: i64) -> Result<AssembleSpec, E> {
            self.visit_f64(x as f64)
        }
        fn visit_u64<E: de::Error>(self, x: u64) -> Result<AssembleSpec, E> {
            self.visit_f64(x as f64)
        }
        fn visit_str<E: de::Error>(self, x: &str) -> Result<AssembleSpec, E> {
            match x.trim() {
                "everywhere" => return Ok(AssembleSpec::Fraction(1.0)),
                "every_robot" => return Ok(AssembleSpec::EveryRobot),
                _ => {}
            }
            let q = Quantity::parse(x).map_err(E::custom)?;
            self.visit_f64(q.si(Kind::Dimensionless).map_err(E::custom)?)
        }
    }
    d.deserialize_any(A).map(Some)
}
