//! The order a local sweep starts its runs in: seed by seed in the experiment's seed order, also
//! when the first runs are done already (a resumed campaign).
use deoc::sweep::local::seed_major;
use deoc::sweep::{plan, Experiment};
use std::path::Path;

fn names(runs: &[deoc::sweep::RunPlan]) -> Vec<&str> {
    runs.iter().map(|r| r.name.as_str()).collect()
}

#[test]
fn runs_start_seed_by_seed_in_the_files_order_even_when_the_first_are_done() {
    let e = Experiment::parse(
        Path::new("order.toml"),
        "name = \"order\"\ntasks = [\"hopper\", \"walker2d\"]\nalgos = [\"ppo\", \"tdeoc\"]\nseeds = [12, 10, 11]\nsteps = 2048\n",
    )
    .unwrap();
    let plans = plan(&e).unwrap();
    let mut all = plans.clone();
    seed_major(&mut all, &plans);
    assert_eq!(
        names(&all),
        [
            "hopper-ppo-s12",
            "hopper-tdeoc-s12",
            "walker2d-ppo-s12",
            "walker2d-tdeoc-s12",
            "hopper-ppo-s10",
            "hopper-tdeoc-s10",
            "walker2d-ppo-s10",
            "walker2d-tdeoc-s10",
            "hopper-ppo-s11",
            "hopper-tdeoc-s11",
            "walker2d-ppo-s11",
            "walker2d-tdeoc-s11",
        ]
    );
    // The first run done: the rest of seed 12 still comes first (the seed of the first run still
    // to do is 10, which used to put seed 12 last).
    let mut rest: Vec<_> = plans.iter().filter(|p| p.name != "hopper-ppo-s12").cloned().collect();
    seed_major(&mut rest, &plans);
    assert_eq!(&names(&rest)[..4], ["hopper-tdeoc-s12", "walker2d-ppo-s12", "walker2d-tdeoc-s12", "hopper-ppo-s10"]);
}
