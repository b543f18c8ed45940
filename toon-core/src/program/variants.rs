//! The program variants a scene needs: one per distinct feature set among its
//! materials, built once each, and nothing for feature sets no material uses.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use super::effects::Effects;
use super::{program_for, ProgramError};
use crate::export::PassModule;

/// One built variant.
#[derive(Debug, Clone)]
pub struct Variant {
    /// Its feature set.
    pub effects: Effects,
    /// Its passes: the outline pass when the outline is on, then the toon pass. Pass
    /// names carry the variant key (`toon.<key>`) unless the variant is a scene's only
    /// one, which keeps the plain names (`outline`, `toon`).
    pub passes: Vec<PassModule>,
    /// The objects (by name) whose materials use it, in scene order.
    pub objects: Vec<String>,
    /// How long building its modules took.
    pub build_time: Duration,
}

/// The variants of one scene, by feature set.
#[derive(Debug, Clone)]
pub struct SceneVariants {
    /// In key order.
    pub variants: Vec<Variant>,
}

impl SceneVariants {
    /// Builds one variant per distinct feature set among `objects` (each object's name
    /// and effects, in scene order; `Scene::variants` passes a scene's).
    pub fn build<'a>(
        objects: impl IntoIterator<Item = (&'a str, Effects)>,
    ) -> Result<SceneVariants, ProgramError> {
        let mut users: BTreeMap<Effects, Vec<String>> = BTreeMap::new();
        for (name, effects) in objects {
            users.entry(effects).or_default().push(name.to_owned());
        }
        let single = users.len() == 1;
        let mut variants = Vec::with_capacity(users.len());
        for (effects, objects) in users {
            let key = effects.key();
            let start = Instant::now();
            let mut passes = program_for(effects, &key)?;
            let build_time = start.elapsed();
            if !single {
                for pass in &mut passes {
                    pass.name = format!("{}.{key}", pass.name);
                }
            }
            variants.push(Variant {
                effects,
                passes,
                objects,
                build_time,
            });
        }
        Ok(SceneVariants { variants })
    }

    /// Every pass of every variant, for `export::emit`.
    pub fn passes(&self) -> Vec<PassModule> {
        self.variants
            .iter()
            .flat_map(|v| v.passes.iter().cloned())
            .collect()
    }
}
