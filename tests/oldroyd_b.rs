//! The viscoelastic reference fluid: an Oldroyd-B polymer (τ + λτ^∇ = η_p(L + Lᵀ)) in a solvent.
//! Every reference here is computed in the test from the closed forms or by integrating the
//! single-mode equations of the box, ρV̇ = −lT − η_s l²V + A f(t), λṪ + T = η_p l V, never by the
//! code under test.

mod common;

use common::columns;

use rheo::engine::domain::PeriodicBox;
use rheo::engine::domain::Vect;
use rheo::engine::driver::{drive, FixedSteps, Flow};
use rheo::engine::force::{ForceContext, ForceModel};
use rheo::engine::isph::{Fluid, Simulation, SimulationBuilder, StepReport};
use rheo::engine::polymer::OldroydB;
use rheo::scenes::lattice::lattice;
use std::f64::consts::PI;

/// G′ and G″ of Oldroyd-B, written out here.
fn oldroyd(eta_s: f64, eta_p: f64, lambda: f64, w: f64) -> (f64, f64) {
    let x = lambda * w;
    (
        eta_p * lambda * w * w / (1.0 + x * x),
        eta_s * w + eta_p * w / (1.0 + x * x),
    )
}

fn sweep(text: &str) -> (tempfile::TempDir, Vec<Vec<f64>>, std::process::Output) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("e.json");
    std::fs::write(&file, text).unwrap();
    let out = dir.path().join("out");
    let o = common::run("sweep", &file, &out, &[]);
    println!("{}", String::from_utf8_lossy(&o.stdout));
    let csv = std::fs::read_to_string(out.join("saos.csv")).unwrap();
    let rows = columns(
        &csv,
        &[
            "omega",
            "G_storage",
            "G_loss",
            "transient_periods",
            "i3_over_i1",
            "strain_amplitude",
        ],
    );
    (dir, rows, o)
}

/// A second Oldroyd-B fluid in other units (ρ 1.3, L 0.8, η_s 0.05, η_p 0.3, λ 0.5): G′ and G″
/// within 1% of theory where 0.1 ≤ λω ≤ 10 and the inertia ratio is at most 1.
#[test]
fn a_second_oldroyd_b_fluid_in_other_units() {
    let (eta_s, eta_p, lam, rho, len) = (0.05, 0.3, 0.5, 1.3, 0.8);
    let (_d, rows, o) = sweep(
        r#"{ "name": "ob2", "dimension": 2,
             "fluid": { "density": 1.3, "viscosity": 0.05, "polymer": { "viscosity": 0.3, "relaxation_time": 0.5 } },
             "box": { "length": [0.8, 0.8], "particles": [48, 48] },
             "saos": { "amplitude": [0.1, 0.2, 0.3], "omega": [0.6, 2.0, 5.0], "periods": 4, "transient_periods": 2 } }"#,
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let l = 2.0 * PI / len;
    for r in &rows {
        let (w, g1, g2) = (r[0], r[1], r[2]);
        let (e1, e2) = oldroyd(eta_s, eta_p, lam, w);
        let inertia = rho * w * w / (l * l) / e1.hypot(e2);
        println!(
            "ω {w}: G' {:+.3}%, G'' {:+.3}% (λω {}, inertia {inertia:.3})",
            100.0 * (g1 / e1 - 1.0),
            100.0 * (g2 / e2 - 1.0),
            lam * w
        );
        assert!(inertia <= 1.0 && (0.1..=10.0).contains(&(lam * w)));
        assert!((g1 / e1 - 1.0).abs() <= 0.01, "ω {w}: G' {g1} against {e1}");
        assert!(
            (g2 / e2 - 1.0).abs() <= 0.01,
            "ω {w}: G'' {g2} against {e2}"
        );
    }
}

/// The settling waits for the fluid's slowest free mode even when the period-to-period test
/// alone would stop early: λ = 2, η_s = 0.01 (the modes decay at only 0.447/s; eight decay
/// times are 5.7 periods at ω = 2), a loose steady tolerance of 5%, and the moduli still within
/// 1% (η_p = 0.4 keeps the inertia ratio at 0.5, where G′ is well conditioned).
#[test]
fn the_settling_waits_for_a_slow_polymer() {
    let (_d, rows, o) = sweep(
        r#"{ "name": "slow", "dimension": 2,
             "fluid": { "density": 1.0, "viscosity": 0.01, "polymer": { "viscosity": 0.4, "relaxation_time": 2.0 } },
             "box": { "length": [1.0, 1.0], "particles": [48, 48] },
             "saos": { "amplitude": 0.1, "omega": [2.0], "periods": 3, "transient_periods": 1, "steady_tolerance": 0.05 } }"#,
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // ρλs² + (ρ + η_s λ l²)s + (η_s + η_p) l² = 0 has Re s = −(ρ + η_s λ l²)/(2ρλ).
    let l2 = 4.0 * PI * PI;
    let decay = (1.0 + 0.01 * 2.0 * l2) / (2.0 * 2.0);
    let needed = (8.0 / decay * 2.0 / (2.0 * PI)).ceil();
    assert!(
        rows[0][3] >= needed,
        "waited {} periods, needs {needed}",
        rows[0][3]
    );
    let (e1, e2) = oldroyd(0.01, 0.4, 2.0, 2.0);
    assert!(
        (rows[0][1] / e1 - 1.0).abs() <= 0.01,
        "G' {} against {e1}",
        rows[0][1]
    );
    assert!(
        (rows[0][2] / e2 - 1.0).abs() <= 0.01,
        "G'' {} against {e2}",
        rows[0][2]
    );
}

/// A constant force switched on at t = 0 (the start-up of shear flow).
#[derive(Debug)]
struct StepShear {
    amplitude: f64,
    wavenumber: f64,
}

impl<const D: usize> ForceModel<D> for StepShear {
    fn name(&self) -> &'static str {
        "step_shear"
    }
    fn add_acceleration(&self, ctx: &ForceContext<'_, D>, acc: &mut [Vect<D>]) {
        for (a, r) in acc.iter_mut().zip(ctx.pos) {
            a[0] += self.amplitude / ctx.density * (self.wavenumber * r[1]).sin();
        }
    }
    fn acceleration_bound(&self, density: f64) -> f64 {
        self.amplitude / density
    }
}

fn box_of(n: usize, fluid: Fluid, polymer: OldroydB, amplitude: f64) -> Simulation<2> {
    let domain = PeriodicBox::new(Vect::<2>::new(1.0, 1.0));
    let (pos, l0) = lattice(&domain, [n, n]);
    SimulationBuilder::new(domain, pos, l0, 1.5 * l0, fluid)
        .forces(vec![Box::new(StepShear {
            amplitude,
            wavenumber: 2.0 * PI,
        })])
        .polymer(Some(polymer))
        .build()
}

fn projected<const D: usize>(sim: &Simulation<D>, l: f64) -> f64 {
    let (num, den) = sim
        .pos()
        .iter()
        .zip(sim.vel())
        .fold((0.0, 0.0), |(a, b), (r, u)| {
            let s = (l * r[1]).sin();
            (a + u[0] * s, b + s * s)
        });
    num / den
}

/// Start-up: V(t) of the box against the single mode integrated here (RK4), elastic overshoot
/// included, within 1% of its peak over the whole transient.
#[test]
fn start_up_follows_the_exact_single_mode_with_its_overshoot() {
    let (rho, eta_s, eta_p, lam, a) = (1.0, 0.05, 0.5, 0.5, 0.5);
    let l = 2.0 * PI;
    let fluid = Fluid {
        density: rho,
        viscosity: eta_s,
    };
    let mut sim = box_of(
        64,
        fluid,
        OldroydB {
            viscosity: eta_p,
            relaxation_time: lam,
        },
        a,
    );
    let dt = 0.005;
    let mut record = vec![(0.0, 0.0)];
    let mut observe = |s: &Simulation<2>, _: &StepReport| {
        record.push((s.t(), projected(s, l)));
        Flow::Continue
    };
    let mut rule = FixedSteps { dt, steps: 600 };
    drive(&mut sim, &mut rule, &mut [&mut observe], None).expect("start-up runs");
    // The exact single mode, RK4 with 20 sub-steps per step.
    let f = |y: [f64; 2]| {
        [
            (a - l * y[1] - eta_s * l * l * y[0]) / rho,
            (eta_p * l * y[0] - y[1]) / lam,
        ]
    };
    let (mut y, h) = ([0.0f64, 0.0], dt / 20.0);
    let mut exact = vec![0.0];
    for _ in 0..600 {
        for _ in 0..20 {
            let k1 = f(y);
            let k2 = f([y[0] + h / 2.0 * k1[0], y[1] + h / 2.0 * k1[1]]);
            let k3 = f([y[0] + h / 2.0 * k2[0], y[1] + h / 2.0 * k2[1]]);
            let k4 = f([y[0] + h * k3[0], y[1] + h * k3[1]]);
            for c in 0..2 {
                y[c] += h / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]);
            }
        }
        exact.push(y[0]);
    }
    let peak = exact.iter().cloned().fold(0.0, f64::max);
    let steady = a / ((eta_s + eta_p) * l * l);
    assert!(
        peak > 1.3 * steady,
        "the exact start-up overshoots: peak {peak}, steady {steady}"
    );
    let worst = record
        .iter()
        .zip(&exact)
        .map(|((_, v), e)| (v - e).abs())
        .fold(0.0, f64::max);
    println!(
        "start-up: peak {peak:.5}, steady {steady:.5}, worst |V − V_exact| {:.3}% of the peak",
        100.0 * worst / peak
    );
    assert!(
        worst <= 0.01 * peak,
        "worst deviation {worst} against the peak {peak}"
    );
}

/// Steady forcing F = A sin(ly) x̂: τ_xx = 2λη_p γ̇² and τ_yy = 0 with γ̇ = (A/(η0 l)) cos(ly),
/// η0 = η_s + η_p, within 2% (the wrong upper-convected sign swaps them).
#[test]
fn steady_shear_has_the_upper_convected_normal_stresses() {
    let (rho, eta_s, eta_p, lam, a) = (1.0, 0.05, 0.5, 0.1, 5.0);
    let l = 2.0 * PI;
    let fluid = Fluid {
        density: rho,
        viscosity: eta_s,
    };
    let mut sim = box_of(
        48,
        fluid,
        OldroydB {
            viscosity: eta_p,
            relaxation_time: lam,
        },
        a,
    );
    let mut rule = rheo::engine::driver::Adaptive {
        t_end: 1.5,
        u_floor: 0.0,
        cap: 0.005,
    };
    drive(&mut sim, &mut rule, &mut [], None).expect("steady shear runs");
    let c = 2.0 * lam * eta_p * (a / ((eta_s + eta_p) * l)).powi(2);
    // Least-squares amplitude of τ_xx and τ_yy on cos²(ly).
    let tau = sim.polymer_stress().unwrap();
    let fit = |k: usize| {
        let (num, den) = sim
            .pos()
            .iter()
            .zip(tau)
            .fold((0.0, 0.0), |(n, d), (r, t)| {
                let b = (l * r[1]).cos().powi(2);
                (n + t[(k, k)] * b, d + b * b)
            });
        num / den
    };
    let (xx, yy) = (fit(0), fit(1));
    println!(
        "τ_xx {xx:.5}, τ_yy {yy:.5} against 2λη_pγ̇² = {c:.5} cos²(ly), Wi = {:.3}",
        lam * a / ((eta_s + eta_p) * l)
    );
    assert!((xx / c - 1.0).abs() <= 0.02, "τ_xx {xx} against {c}");
    assert!(yy.abs() <= 0.02 * c, "τ_yy {yy} against 0 (scale {c})");
    // The steady velocity is Newtonian with η0.
    let v = projected(&sim, l);
    assert!(
        (v / (a / ((eta_s + eta_p) * l * l)) - 1.0).abs() <= 0.02,
        "V {v}"
    );
}

/// A 3D box: one frequency within 2% (a slab 0.2 × 1 × 0.2 with 48 particles per wavelength).
#[test]
fn a_three_dimensional_sweep_point() {
    let (_d, rows, o) = sweep(
        r#"{ "name": "ob3", "dimension": 3,
             "fluid": { "density": 1.0, "viscosity": 0.1, "polymer": { "viscosity": 0.4, "relaxation_time": 0.25 } },
             "box": { "length": [0.2, 1.0, 0.2], "particles": [10, 48, 10] },
             "saos": { "amplitude": 0.5, "omega": [4.0], "periods": 2, "transient_periods": 1 } }"#,
    );
    assert!(
        matches!(o.status.code(), Some(0 | 1)),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let (e1, e2) = oldroyd(0.1, 0.4, 0.25, 4.0);
    let (g1, g2) = (rows[0][1], rows[0][2]);
    println!(
        "3D: G' {:+.3}%, G'' {:+.3}%",
        100.0 * (g1 / e1 - 1.0),
        100.0 * (g2 / e2 - 1.0)
    );
    assert!((g1 / e1 - 1.0).abs() <= 0.02 && (g2 / e2 - 1.0).abs() <= 0.02);
}

/// Oldroyd-B shear stress is exactly linear in this unidirectional flow (τ_yy stays 0, so τ_xy
/// obeys a linear equation), as a Newtonian fluid's is: at strain amplitude about 1 every
/// third harmonic is numerical, and Oldroyd-B's stays at the level of a Newtonian fluid of the
/// same zero-shear viscosity under the symmetric viscous matrix, whose error grows as the
/// lattice shears (measured 9.8e-4 against 5.3e-4; 1.2e-3 with the symmetric matrix in the
/// Oldroyd-B fluid too). The consistent Laplacian (`solver.moment_correction`, which `auto`
/// takes in this periodic box) removes the Newtonian part (1.0e-5), so what Oldroyd-B keeps is
/// its polymer's discretisation.
#[test]
fn large_strain_keeps_the_newtonian_harmonic_level() {
    let base = |fluid: &str, a: f64| {
        format!(
            r#"{{ "name": "big", "dimension": 2, "fluid": {fluid},
                 "box": {{ "length": [1.0, 1.0], "particles": [32, 32] }},
                 "saos": {{ "amplitude": {a}, "omega": [2.0], "periods": 3, "transient_periods": 1 }} }}"#
        )
    };
    let polymer = base(
        r#"{ "density": 1.0, "viscosity": 0.1, "polymer": { "viscosity": 0.4, "relaxation_time": 0.25 } }"#,
        6.0,
    );
    let consistent = base(r#"{ "density": 1.0, "viscosity": 0.5 }"#, 6.0);
    let symmetric = consistent.replace(
        r#""saos":"#,
        r#""solver": { "moment_correction": "off" }, "saos":"#,
    );
    // Three independent runs side by side: a 32² box keeps one core busy at most.
    let [(_a, ob, _), (_b, nw, _), (_c, nc, _)] = std::thread::scope(|s| {
        [&polymer, &symmetric, &consistent]
            .map(|text| s.spawn(move || sweep(text)))
            .map(|run| run.join().expect("sweep thread"))
    });
    println!(
        "strain {:.3} / {:.3}: I3/I1 Oldroyd-B {:.3e}, Newtonian {:.3e}, consistent {:.3e}",
        ob[0][5], nw[0][5], ob[0][4], nw[0][4], nc[0][4]
    );
    assert!(
        ob[0][5] > 0.7 && nw[0][5] > 0.7,
        "strain amplitudes {} {}",
        ob[0][5],
        nw[0][5]
    );
    assert!(
        ob[0][4] <= 3.0 * nw[0][4] + 1e-4,
        "I3/I1 {} against {}",
        ob[0][4],
        nw[0][4]
    );
    assert!(
        nc[0][4] <= 1e-4 && nc[0][4] < 0.1 * nw[0][4],
        "consistent Laplacian I3/I1 {} against {}",
        nc[0][4],
        nw[0][4]
    );
}

/// η_s = 0, the upper-convected Maxwell fluid: the polymer's implicit part alone gives the
/// viscous solve its viscosity, and the moduli follow Maxwell's within 1%.
#[test]
fn the_upper_convected_maxwell_fluid_without_a_solvent() {
    let (_d, rows, o) = sweep(
        r#"{ "name": "ucm", "dimension": 2,
             "fluid": { "density": 1.0, "viscosity": 0.0, "polymer": { "viscosity": 0.5, "relaxation_time": 0.25 } },
             "box": { "length": [1.0, 1.0], "particles": [48, 48] },
             "saos": { "amplitude": 0.5, "omega": [4.0], "periods": 3, "transient_periods": 1 } }"#,
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let (e1, e2) = oldroyd(0.0, 0.5, 0.25, 4.0);
    println!(
        "UCM: G' {:+.3}%, G'' {:+.3}%",
        100.0 * (rows[0][1] / e1 - 1.0),
        100.0 * (rows[0][2] / e2 - 1.0)
    );
    assert!((rows[0][1] / e1 - 1.0).abs() <= 0.01 && (rows[0][2] / e2 - 1.0).abs() <= 0.01);
}
