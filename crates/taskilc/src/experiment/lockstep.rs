//! Learners whose trials run together, [`LANES`](crate::math::lanes::LANES) cases per SIMD
//! vector ([`Lockstep`]).

use crate::experiment::learner::Learner;
use crate::record::{TrialMetrics, TrialRecord};
use crate::sim::{SimError, Simulator};

/// Learners whose trials run together: those whose simulators share a
/// [`LockstepKey`](crate::sim::LockstepKey) in packs of [`LANES`](crate::math::lanes::LANES),
/// integrated in lockstep ([`crate::sim::lockstep`]), the others one by one. Every learner's
/// trials, records, metrics and learned signals are exactly those of [`Learner::run_trial`]
/// (bit for bit): only the time taken differs. (A packed simulator's own scratch is not
/// written: its [`Simulator::last_torque`] is not that of the last trial.)
pub struct Lockstep {
    learners: Vec<Learner>,
    /// The learners' indices by pack, with the pack (`None`: one learner run alone).
    packs: Vec<(Vec<usize>, Option<crate::sim::lockstep::LockstepPack>)>,
}

impl Lockstep {
    /// Groups `learners` into packs, in their order: each learner joins the first open pack of
    /// its key.
    pub fn new(learners: Vec<Learner>) -> Self {
        use crate::math::lanes::LANES;
        let mut groups: Vec<(Option<crate::sim::LockstepKey>, Vec<usize>)> = Vec::new();
        for (i, learner) in learners.iter().enumerate() {
            let key = learner.sim.lockstep_key();
            match groups
                .iter_mut()
                .find(|(k, members)| key.is_some() && *k == key && members.len() < LANES)
            {
                Some((_, members)) => members.push(i),
                None => groups.push((key, vec![i])),
            }
        }
        let packs = groups
            .into_iter()
            .map(|(_, members)| {
                let pack = (members.len() > 1).then(|| {
                    let sims: Vec<&Simulator> = members.iter().map(|&i| &learners[i].sim).collect();
                    crate::sim::lockstep::LockstepPack::new(&sims)
                });
                (members, pack)
            })
            .collect();
        Self { learners, packs }
    }

    /// Every learner alone, none packed: the same results, one case at a time (the reference
    /// [`new`](Self::new) is timed and tested against).
    pub fn one_by_one(learners: Vec<Learner>) -> Self {
        let packs = (0..learners.len()).map(|i| (vec![i], None)).collect();
        Self { learners, packs }
    }

    /// The learners, in the order given.
    pub fn learners(&self) -> &[Learner] {
        &self.learners
    }

    /// The learners back.
    pub fn into_learners(self) -> Vec<Learner> {
        self.learners
    }

    /// How many learners run in lockstep packs (the rest run alone).
    pub fn packed(&self) -> usize {
        self.packs
            .iter()
            .filter(|(_, p)| p.is_some())
            .map(|(m, _)| m.len())
            .sum()
    }

    /// Runs the next trial of every learner `i` with `active[i]` into `recs[i]` (each from
    /// that learner's [`Learner::new_record`] or [`Learner::new_metrics_record`]): for each
    /// learner `None` if it was not run, else
    /// what [`Learner::run_trial`] returns.
    pub fn run_trial(
        &mut self,
        active: &[bool],
        recs: &mut [TrialRecord],
    ) -> Vec<Option<Result<TrialMetrics, SimError>>> {
        use crate::math::lanes::LANES;
        use crate::sim::lockstep::LaneTrial;
        let n = self.learners.len();
        assert!(
            active.len() == n && recs.len() == n,
            "one flag and one record per learner"
        );
        let mut out: Vec<Option<Result<TrialMetrics, SimError>>> = (0..n).map(|_| None).collect();
        let mut recs: Vec<Option<&mut TrialRecord>> = recs.iter_mut().map(Some).collect();
        for (members, pack) in &self.packs {
            let Some(pack) = pack else {
                let i = members[0];
                if active[i] {
                    out[i] = Some(
                        self.learners[i].run_trial(recs[i].as_deref_mut().expect("own record")),
                    );
                }
                continue;
            };
            if !members.iter().any(|&i| active[i]) {
                continue;
            }
            let learners = &self.learners;
            let mut lanes: [Option<LaneTrial<'_, '_>>; LANES] = Default::default();
            for (lane, &i) in lanes.iter_mut().zip(members) {
                if active[i] {
                    let l = &learners[i];
                    *lane = Some(LaneTrial {
                        sim: &l.sim,
                        trial: l.trials_done + 1,
                        v: &l.v,
                        sigma: &l.sigma,
                        rec: recs[i].take().expect("one lane per learner"),
                    });
                }
            }
            let results = pack.run_trial(&mut lanes);
            let done = lanes.map(|lane| lane.map(|lane| lane.rec));
            for ((rec, result), &i) in done.into_iter().zip(results).zip(members) {
                let (Some(rec), Some(result)) = (rec, result) else {
                    continue;
                };
                let learner = &mut self.learners[i];
                out[i] = Some(result.and_then(|()| {
                    let trial = learner.trials_done + 1;
                    learner.learn_from_trial(trial, rec)
                }));
            }
        }
        out
    }
}
