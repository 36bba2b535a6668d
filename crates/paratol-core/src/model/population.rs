//! How a tolerance file's bounded geometric errors are read: as one seeded draw (the
//! paper's single robot), as the whole box (the worst case over every robot the bounds
//! allow) or as a population of draws (Monte Carlo statistics). See
//! docs/tolerance-file.md, "Geometric errors: one robot or all of them".

use nalgebra::Vector6;
use serde::Deserialize;

/// What the analyses do with `geometric_error: {min, max}` bounds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GeomMode {
    /// One robot: every bounded component drawn once from the seed (the paper's Fig. 5).
    #[default]
    Single,
    /// Every robot of the box: the bounded components become bounded variables.
    Worst,
    /// A population of robots drawn from the bounds, analysed one by one.
    Draws,
}

impl GeomMode {
    /// The name used in the tolerance file, on the command line and in outputs.
    pub fn name(self) -> &'static str {
        match self {
            GeomMode::Single => "single",
            GeomMode::Worst => "worst",
            GeomMode::Draws => "draws",
        }
    }
}

/// How one bounded component is drawn between its bounds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Distribution {
    /// Uniform on [min, max].
    #[default]
    Uniform,
    /// Normal with mean (min + max)/2 and 3σ = (max − min)/2, truncated at the bounds
    /// (the usual stack-up convention: ±3σ equal to the tolerance).
    Normal,
}

impl Distribution {
    pub fn name(self) -> &'static str {
        match self {
            Distribution::Uniform => "uniform",
            Distribution::Normal => "normal",
        }
    }
}

/// The bounds a file gave one joint's geometric error: a screw [RX RY RZ TX TY TZ] in the
/// URDF joint frame, before the joint's motion, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeomBounds {
    pub min: Vector6<f64>,
    pub max: Vector6<f64>,
    /// The joint entry's own `distribution:`, else the file's.
    pub distribution: Distribution,
    /// This joint's place in the single draw's sequence (the loader draws the bounded
    /// joints in tree order before a multi-axis joint's error moves to its first axis),
    /// so that [`crate::model::Model::apply_population`] redraws exactly what the file's
    /// `seed:` would have drawn.
    pub draw_order: usize,
}

impl GeomBounds {
    /// The same bounds times `s ≥ 0` (a uniform tolerance scale).
    pub fn scaled(&self, s: f64) -> GeomBounds {
        GeomBounds {
            min: self.min * s,
            max: self.max * s,
            ..*self
        }
    }
}

/// `geometric_errors:` after load, with the command line's overrides applied.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PopulationSpec {
    pub mode: GeomMode,
    /// How many robots `mode: draws` analyses (`None`: the file and the command line
    /// gave no count).
    pub draws: Option<usize>,
    /// The file's default distribution (a joint entry may override it).
    pub distribution: Distribution,
    /// Seed of the single draw and of the population's draws.
    pub seed: u64,
    /// How many of the drawn robots are also analysed in full: the certified error
    /// bounds and the link stress (`None`: none; `--error-draws N` overrides it).
    pub error_draws: Option<usize>,
}

/// The command line's choices over a file's `geometric_errors:` (each `None` keeps the
/// file's): `--geometric-errors MODE`, `--draws N`, `--seed N`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PopulationOverride {
    pub mode: Option<GeomMode>,
    pub draws: Option<usize>,
    pub seed: Option<u64>,
}

impl PopulationOverride {
    /// Whether the command line changes anything.
    pub fn is_empty(&self) -> bool {
        *self == PopulationOverride::default()
    }
}

impl PopulationSpec {
    /// This spec with the command line's choices (see [`PopulationSpec::override_with`]).
    pub fn overridden(&self, o: &PopulationOverride) -> PopulationSpec {
        self.override_with(o.mode, o.draws, o.seed)
    }

    /// This spec with the command line's choices: `--geometric-errors MODE`, `--draws N`
    /// (which implies `draws` unless a mode is given) and `--seed N`.
    pub fn override_with(
        &self,
        mode: Option<GeomMode>,
        draws: Option<usize>,
        seed: Option<u64>,
    ) -> PopulationSpec {
        let mut out = *self;
        if let Some(n) = draws {
            out.draws = Some(n);
            out.mode = GeomMode::Draws;
        }
        if let Some(m) = mode {
            out.mode = m;
        }
        if let Some(s) = seed {
            out.seed = s;
        }
        out
    }
}

impl crate::model::Model {
    /// Applies the command line's choices: the mode and draw count, and a `--seed` that
    /// redraws the single robot exactly as `geometric_errors: {seed: N}` in the file would.
    pub fn apply_population(&mut self, o: &PopulationOverride) {
        self.population = self.population.overridden(o);
        let Some(seed) = o.seed else {
            return;
        };
        let mut order: Vec<usize> = (0..self.geometric_bounds.len())
            .filter(|&j| self.geometric_bounds[j].is_some())
            .collect();
        if order.is_empty() {
            return;
        }
        order.sort_by_key(|&j| self.geometric_bounds[j].map(|b| b.draw_order));
        let mut rng = super::rng::SplitMix64::new(seed);
        for j in order {
            let b = self.geometric_bounds[j].expect("filtered");
            self.geometric_error[j] =
                Some(Vector6::from_fn(|i, _| rng.uniform(b.min[i], b.max[i])));
        }
        self.seed = Some(seed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_imply_the_draws_mode_unless_a_mode_is_named() {
        let base = PopulationSpec::default();
        let d = base.override_with(None, Some(100), Some(3));
        assert_eq!((d.mode, d.draws, d.seed), (GeomMode::Draws, Some(100), 3));
        let w = base.override_with(Some(GeomMode::Worst), Some(100), None);
        assert_eq!((w.mode, w.draws, w.seed), (GeomMode::Worst, Some(100), 0));
        assert_eq!(base.override_with(None, None, None), base);
    }

    #[test]
    fn scaled_bounds_keep_their_distribution() {
        let b = GeomBounds {
            min: Vector6::repeat(-1.0),
            max: Vector6::repeat(2.0),
            distribution: Distribution::Normal,
            draw_order: 0,
        };
        let s = b.scaled(0.5);
        assert_eq!(
            (s.min[0], s.max[5], s.distribution),
            (-0.5, 1.0, Distribution::Normal)
        );
    }
}
