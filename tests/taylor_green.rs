//! Taylor–Green vortex: kinetic-energy decay rate against the exact 2b = −16π²ν (1×1 periodic box).

use rheo::config::taylor_green::TaylorGreenExperiment;
use rheo::config::KernelConfig;
use rheo::engine::driver::equal_steps_to_end;
use rheo::engine::settings::{
    MomentCorrection, ProjectionPositions, ShiftSpeed, Shifting, SolverSettings,
};
use rheo::protocols::taylor_green::{self as tg, l1_errors};
use rheo::protocols::RunContext;
use rheo::scenes::taylor_green;
use rheo_analysis::fit::exponential_rate;

fn run(re: f64, n: usize) -> (f64, f64) {
    // The default settings, kernel included (h = 1.5 L0).
    let h = KernelConfig::default().h_over_dx;
    let mut sim = taylor_green::simulation(n, re, h, SolverSettings::default());
    let nu = 1.0 / re;
    let e0 = sim.kinetic_energy();
    let (mut t, mut e) = (vec![0.0], vec![e0]);
    while sim.kinetic_energy() > 0.5 * e0 {
        let dt = sim.limits(1.0).min();
        sim.step(dt).expect("Taylor–Green run stays stable");
        t.push(sim.t());
        e.push(sim.kinetic_energy());
    }
    let exact = 2.0 * taylor_green::decay_rate(nu, 1.0);
    (exponential_rate(&t, &e).unwrap(), exact)
}

#[test]
fn energy_decay_rate_re100_within_1_percent() {
    let (measured, exact) = run(100.0, 64);
    let err = measured / exact - 1.0;
    println!(
        "Re=100: measured {measured:.5}, exact {exact:.5}, error {:.3}%",
        100.0 * err
    );
    assert!(err.abs() < 0.01, "decay-rate error {:.3}%", 100.0 * err);
}

#[test]
fn energy_decay_rate_re10_within_1_percent() {
    let (measured, exact) = run(10.0, 64);
    let err = measured / exact - 1.0;
    println!(
        "Re=10: measured {measured:.5}, exact {exact:.5}, error {:.3}%",
        100.0 * err
    );
    assert!(err.abs() < 0.01, "decay-rate error {:.3}%", 100.0 * err);
}

/// Peak speed against the exact U e^{bt} at t = 0.25 (Re 100, 64²), with and without the
/// kernel-gradient correction, at h = 1.3 and 1.5 L0.
fn peak_speed_error(h_over_dx: f64, kernel_correction: bool) -> f64 {
    let settings = SolverSettings {
        kernel_correction,
        ..SolverSettings::default()
    };
    let mut sim = taylor_green::simulation(64, 100.0, h_over_dx, settings);
    let t_end = 0.25;
    while sim.t() < t_end - 1e-12 {
        let dt = sim.limits(1.0).min().min(t_end - sim.t());
        sim.step(dt).expect("Taylor–Green run stays stable");
    }
    let u_max = sim.vel().iter().map(|u| u.norm()).fold(0.0, f64::max);
    u_max / (taylor_green::decay_rate(0.01, 1.0) * sim.t()).exp() - 1.0
}

#[test]
fn kernel_correction_brings_the_peak_speed_to_the_exact_decay() {
    for h in [1.3, 1.5] {
        let (raw, cor) = (peak_speed_error(h, false), peak_speed_error(h, true));
        println!(
            "h = {h} L0: max|u| error raw {:+.3}%, corrected {:+.3}%",
            100.0 * raw,
            100.0 * cor
        );
        assert!(
            cor.abs() < 0.003,
            "corrected error {:.3}% at h = {h}",
            100.0 * cor
        );
        assert!(
            raw.abs() > 2.0 * cor.abs(),
            "raw {raw} against corrected {cor}"
        );
    }
}

/// L1 velocity error against the exact vortex (the analytic field at each particle) at t = 0.2
/// (Re 100, 64², h = 1.5 L0, the CFL step), the step's operators built at `positions`.
fn l1_velocity(positions: ProjectionPositions) -> f64 {
    let settings = SolverSettings {
        projection_positions: positions,
        ..SolverSettings::default()
    };
    l1_velocity_with(settings, 1.5)
}

/// L1 velocity error at t = 0.2 (Re 100, 64²) with these settings and h / L0.
fn l1_velocity_with(settings: SolverSettings, h_over_dx: f64) -> f64 {
    let mut sim = taylor_green::simulation(64, 100.0, h_over_dx, settings);
    let t_end = 0.2;
    while sim.t() < t_end * (1.0 - 1e-12) {
        let dt = equal_steps_to_end(sim.limits(1.0).min(), t_end - sim.t());
        sim.step(dt).expect("Taylor–Green run stays stable");
    }
    l1_errors(&sim, 0.01).0
}

/// Built at x^n, u^{n+1} is divergence-free where the particles were, a step of travel from
/// where they end; built at x^n + Δt u^n, it is O(Δt²) from there. Measured with the consistent
/// viscous Laplacian (the default): 0.351% and 0.147% (0.335% and 0.168% with the symmetric
/// one); the bounds leave 35% for round-off of the disorder and fail if the gain falls below 1.7×.
#[test]
fn advecting_before_the_projection_halves_the_l1_velocity_error() {
    let start = l1_velocity(ProjectionPositions::Start);
    let advected = l1_velocity(ProjectionPositions::Advected);
    println!(
        "L1 u at t = 0.2, 64²: start {:.3}%, advected {:.3}%",
        100.0 * start,
        100.0 * advected
    );
    assert!(advected < 0.002, "advected {:.3}%", 100.0 * advected);
    assert!(
        advected * 1.7 < start,
        "start {start} against advected {advected}"
    );
}

/// With the consistent viscous Laplacian at h = 1.3 L0 what is left of the advected scheme's
/// error is time's: a particle turning at rate Ω (2π in the vortex core) loses (ΩΔt)²/4 of its
/// speed per step when ∇p acts at x^n + Δt u^n, about 0.1% by t = 0.2 at 64²; with ∇p mapped
/// to mid-step it is gone, and halving the step leaves the error where it is. Measured (64²,
/// t = 0.2): advected 0.134%, midpoint 0.034% at the CFL step; the bounds leave 30%.
#[test]
fn the_midstep_pressure_removes_the_time_error_of_a_turning_flow() {
    let consistent = |positions, cfl| SolverSettings {
        projection_positions: positions,
        moment_correction: MomentCorrection::Viscous,
        cfl,
        ..SolverSettings::default()
    };
    let advected = l1_velocity_with(consistent(ProjectionPositions::Advected, 0.05), 1.3);
    let midpoint = l1_velocity_with(consistent(ProjectionPositions::Midpoint, 0.05), 1.3);
    let halved = l1_velocity_with(consistent(ProjectionPositions::Midpoint, 0.025), 1.3);
    println!(
        "L1 u at t = 0.2, 64², h 1.3: advected {:.4}%, midpoint {:.4}%, midpoint at half the step {:.4}%",
        100.0 * advected,
        100.0 * midpoint,
        100.0 * halved
    );
    assert!(midpoint < 4.5e-4, "midpoint {:.4}%", 100.0 * midpoint);
    assert!(
        midpoint * 3.0 < advected,
        "advected {advected} against midpoint {midpoint}"
    );
    assert!(
        (halved / midpoint - 1.0).abs() < 0.3,
        "midpoint {midpoint} against half the step {halved}"
    );
}

/// Shifting by each particle's own speed leaves the disorder that gathers at the vortex's
/// stagnation points to the step's own damping, which shrinks with Δt, so the error grows as the
/// step is refined; one coefficient from the largest speed keeps it. Measured (64², t = 0.2,
/// L1 u against the exact vortex, steps from `limits`): at a quarter of the CFL step particle
/// 0.070%, largest speed 0.0325% (0.0266% at the CFL step); the bounds leave about 25–40%.
#[test]
fn shifting_by_the_largest_speed_keeps_the_error_as_the_step_shrinks() {
    let with = |speed, cfl| SolverSettings {
        shifting: Shifting {
            speed,
            ..Shifting::default()
        },
        cfl,
        ..SolverSettings::default()
    };
    let particle = l1_velocity_with(with(ShiftSpeed::Particle, 0.0125), 1.5);
    let max = l1_velocity_with(with(ShiftSpeed::Max, 0.0125), 1.5);
    let max_cfl = l1_velocity_with(with(ShiftSpeed::Max, 0.05), 1.5);
    println!(
        "L1 u at t = 0.2, 64², a quarter of the CFL step: particle {:.4}%, largest speed {:.4}% (at the CFL step {:.4}%)",
        100.0 * particle,
        100.0 * max,
        100.0 * max_cfl
    );
    assert!(max < 4.5e-4, "largest speed {:.4}%", 100.0 * max);
    assert!(
        max < 1.5 * max_cfl,
        "largest speed {max} against {max_cfl} at the CFL step"
    );
    assert!(
        particle > 1.8 * max,
        "particle {particle} against largest speed {max}"
    );
}

/// L1 velocity error against the exact vortex (Re 100, 64², h = 1.5 L0, no shifting) at
/// t = 0.1 after `steps` equal steps, with `sweeps` projection sweeps.
fn unshifted_l1_after(steps: usize, sweeps: usize) -> f64 {
    let settings = SolverSettings {
        projection_sweeps: sweeps,
        shifting: Shifting {
            enabled: false,
            ..Shifting::default()
        },
        ..SolverSettings::default()
    };
    let mut sim = taylor_green::simulation(64, 100.0, 1.5, settings);
    let dt = 0.1 / steps as f64;
    for _ in 0..steps {
        sim.step(dt)
            .expect("unshifted vortex stays stable to t = 0.1");
    }
    l1_errors(&sim, 0.01).0
}

/// The exact vortex (any Re, periodic box) against 8 CFL steps (Δt = 4e-3) and the CFL step
/// (5e-4) at 64², t = 0.1, unshifted, so that only the projection's time error moves the
/// result. With one PPE solve the residual divergence it leaves makes the step first order:
/// 0.127% against 0.092% (+38%). Three sweeps leave 0.0936% against 0.0904% (+3.6%); their
/// self-convergence order at 100² is 2.0 (README, "Projection sweeps").
#[test]
fn projection_sweeps_remove_the_first_order_time_error() {
    let one = (unshifted_l1_after(25, 0), unshifted_l1_after(200, 0));
    let swept = (unshifted_l1_after(25, 3), unshifted_l1_after(200, 3));
    println!(
        "L1 u at t = 0.1, 64², unshifted, Δt = 4e-3 / 5e-4: one solve {:.4}% / {:.4}%, three sweeps {:.4}% / {:.4}%",
        100.0 * one.0,
        100.0 * one.1,
        100.0 * swept.0,
        100.0 * swept.1
    );
    assert!(
        swept.0 / swept.1 - 1.0 < 0.06,
        "three sweeps: {swept:?} (the time error should be a few per cent of the spatial one)"
    );
    assert!(
        one.0 / one.1 - 1.0 > 0.25,
        "one solve: {one:?} (its first-order time error should show at 8 CFL steps)"
    );
}

/// The step-halving estimates of 48² (Re 100) runs to `t_end` in `steps` and 2·`steps` equal
/// steps with the solver settings `solver` (a JSON object; `dt` is set here).
fn step_halving_pair(t_end: f64, steps: usize, solver: serde_json::Value) -> (f64, f64) {
    let (a, b) = step_halvings(t_end, steps, solver);
    (a.l1_velocity, b.l1_velocity)
}

/// The companions' records of `step_halving_pair`.
fn step_halvings(
    t_end: f64,
    steps: usize,
    solver: serde_json::Value,
) -> (tg::StepHalving, tg::StepHalving) {
    let at = |steps: usize| {
        let mut solver = solver.clone();
        solver["dt"] = serde_json::json!(t_end / steps as f64);
        let exp: TaylorGreenExperiment = serde_json::from_value(serde_json::json!({
            "name": "t", "reynolds": 100.0, "particles": 48, "t_end": t_end,
            "kernel": { "h_over_dx": 1.5 }, "step_halving": true, "solver": solver
        }))
        .expect("a valid Taylor–Green experiment");
        let r = tg::run(&exp, &RunContext::default());
        assert!(r.failure.is_none(), "{:?}", r.failure);
        let half = r.step_halving.expect("step halving asked for");
        assert_eq!(half.cost.steps, 2 * r.cost.steps);
        half
    };
    let pair = (at(steps), at(2 * steps));
    println!(
        "t_end {t_end}, {steps} steps, {solver}: halving estimates {:.4e}, {:.4e}; of the error fields {:.4e}, {:.4e}",
        pair.0.l1_velocity, pair.1.l1_velocity, pair.0.l1_velocity_error, pair.1.l1_velocity_error
    );
    pair
}

/// The step-halving estimate (the run against one at half its step, particle by particle)
/// fits the time order with no exact solution: Richardson's C Δt^p (1 − 2^−p). From Δt = 4e-3
/// to 2e-3 at 48², unshifted, one PPE solve is first order (the projection's residual
/// divergence; order 1.01 measured) and three sweeps nearly second (1.86 measured: the 2.5% of
/// the residual that D·G does not reach is a first-order remainder, which takes over at smaller
/// steps and coarser lattices, 1.33 from 2e-3 to 1e-3 here; README, "Projection sweeps"). The
/// incremental projection's one solve leaves a residual O(Δt²): 1.89 measured.
#[test]
fn step_halving_measures_the_time_order() {
    let order = |(coarse, fine): (f64, f64)| (coarse / fine).log2();
    let unshifted = |sweeps: usize| serde_json::json!({ "projection_sweeps": sweeps, "shifting": { "enabled": false } });
    let one = order(step_halving_pair(0.1, 25, unshifted(0)));
    let swept = order(step_halving_pair(0.1, 25, unshifted(3)));
    let mut incremental = unshifted(0);
    incremental["incremental_projection"] = serde_json::json!(true);
    let incremental = order(step_halving_pair(0.1, 25, incremental));
    println!("orders from Δt = 4e-3 to 2e-3: one solve {one:.3}, three sweeps {swept:.3}, incremental {incremental:.3}");
    assert!((0.9..1.1).contains(&one), "one solve: order {one}");
    assert!((1.7..2.1).contains(&swept), "three sweeps: order {swept}");
    assert!(
        (1.7..2.1).contains(&incremental),
        "incremental: order {incremental}"
    );
}

/// Shifted (default shifting, 48², t = 0.05, Δt = 2e-3 to 1e-3) the stepped run is first
/// order: the shift after each step is a Lie splitting, half a shift ahead of the Strang state.
/// Ending half a shift back (`splitting: strang`) takes that offset away. Measured with three
/// sweeps: lie 7.98e-5 → 3.98e-5 (order 1.01), strang order 1.58 (at one index the runs'
/// particle paths, O(Δt) apart, add a first-order ∇u·Δx; the error fields' test below takes it
/// out); with the incremental projection's one solve: lie 0.97, strang 1.58.
#[test]
fn ending_half_a_shift_back_removes_the_splitting_offset() {
    let order = |(coarse, fine): (f64, f64)| (coarse / fine).log2();
    let projections = [
        (
            "three sweeps",
            serde_json::json!({ "projection_sweeps": 3 }),
        ),
        (
            "incremental",
            serde_json::json!({ "incremental_projection": true }),
        ),
    ];
    for (label, solver) in projections {
        let shifted = |splitting: &str| {
            let mut s = solver.clone();
            s["shifting"] = serde_json::json!({ "splitting": splitting });
            step_halving_pair(0.05, 25, s)
        };
        let (lie, strang) = (shifted("lie"), shifted("strang"));
        let (p_lie, p_strang) = (order(lie), order(strang));
        println!("{label}: orders lie {p_lie:.3}, strang {p_strang:.3}");
        assert!((0.9..1.1).contains(&p_lie), "{label}, lie: order {p_lie}");
        assert!(p_strang > 1.35, "{label}, strang: order {p_strang}");
        assert!(
            strang.0 < 0.25 * lie.0,
            "{label}: strang {strang:?} against lie {lie:?}"
        );
    }
}

/// Shifted runs at Δt and Δt/2 move their particles along paths O(Δt) apart, and the velocity
/// at one index then differs by ∇u·Δx as well as by the time error. The difference of the two
/// runs' error fields, each against the exact vortex at its own positions, takes that out to
/// first order (48², t = 0.05, incremental projection, Strang end, A = 4, 2e-3 → 1e-3). The
/// error fields' bound also fails the step that moved its particles by the velocity already
/// carried to the shifted position (a further Δt ∇u·δr/2 a step, which gave 1.58 here).
#[test]
fn the_error_fields_take_the_shifted_paths_out_of_step_halving() {
    let solver = serde_json::json!({ "incremental_projection": true,
        "shifting": { "coefficient": 4.0, "splitting": "strang" } });
    let (a, b) = step_halvings(0.05, 25, solver);
    let order = |x: f64, y: f64| (x / y).log2();
    let (at_index, of_errors) = (
        order(a.l1_velocity, b.l1_velocity),
        order(a.l1_velocity_error, b.l1_velocity_error),
    );
    println!("orders: at one index {at_index:.3}, of the error fields {of_errors:.3}");
    // Measured: 2.57e-5 → 1.11e-5 (order 1.21) at one index, 1.35e-5 → 3.63e-6 (1.90) of the
    // error fields.
    assert!((1.0..1.4).contains(&at_index), "at one index: {at_index}");
    assert!(of_errors > 1.75, "of the error fields: {of_errors}");
    assert!(
        a.l1_velocity_error < 0.7 * a.l1_velocity,
        "{} against {}",
        a.l1_velocity_error,
        a.l1_velocity
    );
}

/// The n² vortex (Re 100, h 1.5 L0) to t = 0.2 at the CFL step under `settings`, the lattice
/// moved by `offset` spacings: the simulation at the end.
fn vortex(n: usize, offset: f64, settings: SolverSettings) -> rheo::engine::isph::Simulation<2> {
    let mut sim = taylor_green::simulation_offset(n, offset, 100.0, 1.5, settings);
    let t_end = 0.2;
    while sim.t() < t_end * (1.0 - 1e-12) {
        let dt = equal_steps_to_end(sim.limits(1.0).min(), t_end - sim.t());
        sim.step(dt).expect("Taylor–Green run stays stable");
    }
    sim
}

/// On the n ≡ 2 lattice, rows lie on the separatrix x = 1/4, and the mirror symmetry about it,
/// which the flow, the operators and the shift all keep, holds them there (but for a small
/// asymmetry, amplified) while the shift rearranges every other row; moving the lattice by half a spacing takes them
/// off it, and the L1 velocity error against the exact vortex falls (measured 0.333% → 0.225%,
/// the ratio 0.68; the bound 0.8 fails if the locked rows stop costing accuracy).
#[test]
fn rows_on_the_separatrices_stay_there_and_cost_accuracy() {
    let on_line = |x: f64| (x - 0.25).abs() < 1e-12;
    let locked = vortex(34, 0.0, SolverSettings::default());
    let start: Vec<usize> = {
        let fresh = taylor_green::simulation_offset(34, 0.0, 100.0, 1.5, SolverSettings::default());
        (0..fresh.len())
            .filter(|&i| on_line(fresh.pos()[i][0]))
            .collect()
    };
    assert_eq!(start.len(), 34, "one row of 34 particles starts on x = 1/4");
    let drift = start
        .iter()
        .map(|&i| (locked.pos()[i][0] - 0.25).abs())
        .fold(0.0, f64::max);
    // Particles keep their indices, so the row is the same particles at the end. Something
    // at round-off or solver-tolerance level breaks the symmetry (not traced) and the shifted
    // arrangement amplifies it (measured 1.5e-3 spacings by t = 0.2), far below the 0.02
    // spacings that free the rows.
    println!(
        "the row's largest drift off x = 1/4: {:.2e} spacings",
        drift * 34.0
    );
    assert!(drift * 34.0 < 0.01, "the row left x = 1/4 by {drift:e}");
    let moved_fresh =
        taylor_green::simulation_offset(34, 0.5, 100.0, 1.5, SolverSettings::default());
    let nearest = moved_fresh
        .pos()
        .iter()
        .map(|r| (r[0] - 0.25).abs())
        .fold(f64::INFINITY, f64::min);
    assert!(
        nearest > 0.4 / 34.0,
        "moved lattice still has a row at {nearest}"
    );
    let moved = vortex(34, 0.5, SolverSettings::default());
    let (e_locked, e_moved) = (l1_errors(&locked, 0.01).0, l1_errors(&moved, 0.01).0);
    println!(
        "34², t = 0.2: L1 u {:.4}% on the separatrices, {:.4}% off them",
        100.0 * e_locked,
        100.0 * e_moved
    );
    assert!(e_moved < 0.8 * e_locked, "{e_moved} against {e_locked}");
}

/// Issue 16 item 4: shifting by the largest speed (`speed: "max"`, one D for every particle)
/// lifts the separatrix penalty. The 34² lattice, rows on the separatrices, against the n ≡ 0
/// series (32², 48²) read between them as a power law, at h 1.5, t = 0.2, the CFL step
/// (measured: gap 15.7% with the largest speed, 0.139% against 0.120%; 47% with each
/// particle's own speed, the default, which leaves the saddle's particle unshifted). The bound
/// is the 20%; the default must miss it by half as much again, or the contrast is gone.
#[test]
fn shifting_by_the_largest_speed_lifts_the_separatrix_penalty() {
    let gap = |speed| {
        let settings = SolverSettings {
            shifting: Shifting {
                speed,
                ..Shifting::default()
            },
            ..SolverSettings::default()
        };
        let e = |n: usize| l1_errors(&vortex(n, 0.0, settings.clone()), 0.01).0;
        let aligned = [(32.0, e(32)), (48.0, e(48))];
        rheo_analysis::convergence::largest_gap(&[(34.0, e(34))], &aligned)
            .expect("34 lies between 32 and 48")
            .0
    };
    let (max, particle) = (gap(ShiftSpeed::Max), gap(ShiftSpeed::Particle));
    println!(
        "34² on the separatrices against 32²–48²: largest speed {:.1}%, particle speed {:.1}%",
        100.0 * max,
        100.0 * particle
    );
    assert!(max < 0.2, "largest speed: gap {:.1}%", 100.0 * max);
    assert!(
        particle > 0.3,
        "particle speed: gap {:.1}%",
        100.0 * particle
    );
}
