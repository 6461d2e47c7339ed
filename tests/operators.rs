//! Discrete operators on analytic fields on periodic lattices (physics.md, "Discrete operators").

mod common;
use common::{cloud, gain, rel_l2, Cloud};
use rheo::engine::consistent_laplacian::{laplacian_moment_defect, laplacian_tensor};
use rheo::engine::domain::{PeriodicBox, Vect};
use rheo::engine::kernel::WendlandC4;
use rheo::engine::neighbours::{build_pairs, Pairs};
use rheo::engine::operators::{
    central_viscous, corrected_divergence, corrected_velocity_gradient, divergence,
    gradient_correction, laplacian_correction, neg_laplacian_values, pressure_gradient,
    shepard_average,
};
use rheo::engine::settings::GradientForm;
use rheo::engine::sparse::{Pattern, SymOp};
use std::f64::consts::PI;

/// ∇²f at every particle with the Morris/Brookshaw operator, renormalised or not.
fn laplacian<const D: usize>(c: &Cloud<D>, f: &[f64], corrected: bool) -> Vec<f64> {
    let pattern = Pattern::from_pairs(&c.pairs);
    let mut corr = vec![1.0; f.len()];
    laplacian_correction(&c.pairs, c.volume, &mut corr);
    let mut val = Vec::new();
    neg_laplacian_values(
        &c.pairs,
        &pattern,
        c.volume,
        corrected.then_some(&corr[..]),
        &mut val,
    );
    let mut out = vec![0.0; f.len()];
    SymOp {
        pattern: &pattern,
        val: &val,
    }
    .mul(f, &mut out);
    out.iter().map(|x| -x).collect()
}

fn product_of_sines<const D: usize>(r: &Vect<D>) -> f64 {
    (0..D).map(|k| (2.0 * PI * r[k]).sin()).product()
}

#[test]
fn renormalised_laplacian_of_sin_sin_is_exact_to_half_a_percent_in_2d() {
    for &jitter in &[0.0, 0.03] {
        let c = cloud::<2>(48, 1.3, 0.01, jitter);
        let f: Vec<f64> = c.pos.iter().map(product_of_sines).collect();
        let exact: Vec<f64> = f.iter().map(|v| -8.0 * PI * PI * v).collect();
        let raw = laplacian(&c, &f, false);
        let cor = laplacian(&c, &f, true);
        let (g_raw, g_cor) = (gain(&raw, &exact) - 1.0, gain(&cor, &exact) - 1.0);
        println!(
            "jitter {jitter}: raw gain {g_raw:+.4e}, corrected {g_cor:+.4e}, corrected L2 {:.3e}",
            rel_l2(&cor, &exact)
        );
        // physics.md measures the raw bias at about −3% (h = 1.3 L0, η² = 0.01 h²): it must show.
        assert!(g_raw < -0.02 && g_raw > -0.045, "raw bias {g_raw}");
        assert!(g_cor.abs() < 5e-3, "corrected bias {g_cor}");
        // Pointwise, the Brookshaw form is not consistent on a disordered set: its noise grows
        // with the jitter even where the mean gain is right.
        let pointwise = if jitter == 0.0 { 0.01 } else { 0.3 };
        assert!(rel_l2(&cor, &exact) < pointwise);
    }
}

#[test]
fn renormalised_laplacian_removes_the_bias_in_3d() {
    let c = cloud::<3>(20, 1.3, 0.01, 0.0);
    let f: Vec<f64> = c.pos.iter().map(|r| (2.0 * PI * r[0]).sin()).collect();
    let exact: Vec<f64> = f.iter().map(|v| -4.0 * PI * PI * v).collect();
    let raw = gain(&laplacian(&c, &f, false), &exact) - 1.0;
    let cor = gain(&laplacian(&c, &f, true), &exact) - 1.0;
    println!("3D raw gain {raw:+.4e}, corrected {cor:+.4e}");
    assert!(
        cor.abs() < 1e-2 && cor.abs() < 0.5 * raw.abs(),
        "raw {raw}, corrected {cor}"
    );
}

/// The central viscous operator is ∇²u + 2∇(∇·u): a shear wave u = (sin 2πy, 0) feels
/// −4π² u, a compression wave u = (sin 2πx, 0) three times that. It samples the lattice's
/// fourth moments, which a square lattice does not make isotropic at small h: the shear gain
/// is measured at −18% for h = 1.5 L0, and the bias must shrink as the support grows (within
/// 5% for both waves at h = 2.5 L0).
#[test]
fn central_viscous_operator_is_the_laplacian_plus_twice_grad_div() {
    let gains = |h_over_dx: f64| -> [f64; 2] {
        let c = cloud::<2>(48, h_over_dx, 0.01, 0.0);
        let mut out = vec![Vect::<2>::zeros(); c.pos.len()];
        [(1usize, 1.0), (0usize, 3.0)].map(|(axis, factor)| {
            let u: Vec<Vect<2>> = c
                .pos
                .iter()
                .map(|r| Vect::<2>::new((2.0 * PI * r[axis]).sin(), 0.0))
                .collect();
            central_viscous(&c.pairs, c.volume, &u, &mut out);
            let got: Vec<f64> = out.iter().map(|a| a[0]).collect();
            let exact: Vec<f64> = u.iter().map(|v| -factor * 4.0 * PI * PI * v[0]).collect();
            // No force across the wave, and the field is the wave's shape, not just its mean.
            assert!(out.iter().all(|a| a[1].abs() < 1e-9 * 4.0 * PI * PI));
            assert!((rel_l2(&got, &exact) - (gain(&got, &exact) - 1.0).abs()).abs() < 1e-3);
            gain(&got, &exact) - 1.0
        })
    };
    let coarse = gains(1.5);
    let wide = gains(2.5);
    println!("gain errors (shear, compression): h = 1.5 L0 {coarse:+.4?}, h = 2.5 L0 {wide:+.4?}");
    assert!(
        coarse[1].abs() < 0.05,
        "compression at h = 1.5 L0: {}",
        coarse[1]
    );
    assert!(wide.iter().all(|g| g.abs() < 0.05), "h = 2.5 L0: {wide:?}");
    assert!(
        wide[0].abs() < 0.5 * coarse[0].abs(),
        "shear bias does not shrink"
    );
}

/// The pairs of `pos` in `domain` for smoothing length `h`, η² = 0.01 h².
fn pairs_of(domain: &PeriodicBox<2>, h: f64, pos: &[Vect<2>]) -> Pairs<2> {
    let kernel = WendlandC4::<2>::new(h);
    let mut pairs = Pairs::default();
    build_pairs(domain, &kernel, 0.01 * h * h, pos, &mut pairs);
    pairs
}

/// On the hexagonal lattice the central operator's fourth moments are isotropic: a transverse
/// wave's gain against the continuum ν∇²u = −k²u is the same in every direction (within 1e-4 of
/// each other), where the square lattice's runs from −18% to +16%. At k L0 = 0.02 the gain is the
/// lattice's second moment −Σ_j V (W′/r) r² / d, 0.9939161 at h = 1.5 L0 (independent Python
/// sum over the infinite hexagonal lattice of the Wendland C4 polynomial; 0.9788 with the
/// Laplacian weight's η² = 0.01 h², which the operator no longer takes). Evaluated at the centre
/// of a hexagonal disc of radius 12 L0, whose kernel support lies inside the disc.
#[test]
fn central_viscous_operator_is_isotropic_on_the_hexagonal_lattice() {
    use rheo::config::droplet::Packing;
    use rheo::scenes::droplet::lattice_drop;
    let (l0, h_over_dx, k) = (1.0, 1.5, 0.02);
    let domain = PeriodicBox::new(Vect::<2>::repeat(60.0));
    let c = Vect::<2>::repeat(30.0);
    let gains = |packing| -> Vec<f64> {
        let pos = lattice_drop(c, Vect::<2>::repeat(12.0), 0.0, l0, packing);
        let pairs = pairs_of(&domain, h_over_dx * l0, &pos);
        // The particle nearest the centre (the hexagonal disc has one on it).
        let i = (0..pos.len())
            .min_by(|&a, &b| (pos[a] - c).norm().total_cmp(&(pos[b] - c).norm()))
            .unwrap();
        [0.0f64, 15.0, 30.0, 45.0, 60.0]
            .iter()
            .map(|deg| {
                let (s, co) = deg.to_radians().sin_cos();
                let (kv, t) = (Vect::<2>::new(co, s) * k, Vect::<2>::new(-s, co));
                // The wave's crest at particle i: u = t cos(k·(r − r_i)).
                let u: Vec<Vect<2>> = pos
                    .iter()
                    .map(|r| t * kv.dot(&(r - pos[i])).cos())
                    .collect();
                let mut out = vec![Vect::<2>::zeros(); pos.len()];
                central_viscous(&pairs, l0 * l0, &u, &mut out);
                out[i].dot(&t) / (-k * k)
            })
            .collect()
    };
    let hex = gains(Packing::Hexagonal);
    let square = gains(Packing::Square);
    println!("gains by direction 0–60°: hexagonal {hex:.5?}, square {square:.5?}");
    let spread = |g: &[f64]| {
        g.iter().cloned().fold(f64::MIN, f64::max) - g.iter().cloned().fold(f64::MAX, f64::min)
    };
    assert!(spread(&hex) < 1e-4, "{hex:?}");
    assert!(hex.iter().all(|g| (g - 0.9939161).abs() < 2e-4), "{hex:?}");
    assert!(spread(&square) > 0.3, "{square:?}");
}

/// A drop's viscous dissipation falls short by a surface layer: the central operator is a sum of
/// pair dashpots, and a particle near the edge has no partners outside the drop, so the pairs'
/// dissipation −Σ_i V u_i·μLu_i misses a band about the kernel's first moment wide. The mode-2
/// flow u = (x, −y) about the centre (∇²u = 0, continuum dissipation 2μ∫e:e = 4μ·N V) on the
/// lattice discs `rheo oscillate` builds (h = 1.5 L0) gives, from an independent Python sum over
/// the same sites: hexagonal 0.9247132, 0.9589088, 0.9763589 at R/L0 = 12, 24, 48 (a deficit of
/// 7.5, 4.1 and 2.4%: the lattice's bulk 0.6% plus a surface part that halves as R doubles,
/// first order in L0/R), the same at 30°; square 1.1262606 along the axes and 0.7850127 at 45°
/// (R/L0 = 24). This is most of the oscillating drop's decay-rate deficit (issue 14: hexagonal
/// −5.6% at R/L0 = 24) and the sign and size of the square drop's +7% and −21%.
#[test]
fn a_drops_pair_dissipation_misses_a_surface_layer() {
    use rheo::config::droplet::Packing;
    use rheo::scenes::droplet::lattice_drop;
    let (l0, h) = (1.0, 1.5);
    let ratio = |radius: f64, packing, degrees: f64| -> f64 {
        let side = 2.0 * radius + 6.0 * h;
        let domain = PeriodicBox::new(Vect::<2>::repeat(side));
        let c = Vect::<2>::repeat(0.5 * side);
        let pos = lattice_drop(c, Vect::<2>::repeat(radius), 0.0, l0, packing);
        let pairs = pairs_of(&domain, h, &pos);
        // Extension along the direction at `degrees`: u = (cos 2θ x + sin 2θ y, sin 2θ x − cos 2θ y).
        let (s, co) = (2.0 * degrees.to_radians()).sin_cos();
        let u: Vec<Vect<2>> = pos
            .iter()
            .map(|r| {
                let d = r - c;
                Vect::<2>::new(co * d.x + s * d.y, s * d.x - co * d.y)
            })
            .collect();
        let mut lu = vec![Vect::<2>::zeros(); pos.len()];
        let volume = l0 * l0;
        central_viscous(&pairs, volume, &u, &mut lu);
        let dissipation: f64 = -u.iter().zip(&lu).map(|(a, b)| a.dot(b)).sum::<f64>() * volume;
        dissipation / (4.0 * pos.len() as f64 * volume)
    };
    let cases = [
        (12.0, Packing::Hexagonal, 0.0, 0.9247132153),
        (24.0, Packing::Hexagonal, 0.0, 0.9589088408),
        (24.0, Packing::Hexagonal, 30.0, 0.9589088408),
        (48.0, Packing::Hexagonal, 0.0, 0.9763588872),
        (24.0, Packing::Square, 0.0, 1.1262606367),
        (24.0, Packing::Square, 45.0, 0.7850126899),
    ];
    for (radius, packing, degrees, python) in cases {
        let got = ratio(radius, packing, degrees);
        println!("R/L0 {radius} {packing:?} {degrees}°: dissipation / 2μ∫e:e = {got:.10}");
        assert!((got - python).abs() < 1e-8, "{got} against {python}");
    }
}

/// −Σ_j V x_ij² W'(r)/r on the infinite 2D unit lattice: the second moment that the gradient
/// and divergence carry, summed directly from the kernel polynomial (independent of the engine).
fn lattice_moment_2d(h_over_dx: f64) -> f64 {
    let alpha = 9.0 / (4.0 * PI) / (h_over_dx * h_over_dx);
    let mut m = 0.0;
    for i in -6i32..=6 {
        for j in -6i32..=6 {
            let r = ((i * i + j * j) as f64).sqrt();
            let q = r / h_over_dx;
            if r > 0.0 && q < 2.0 {
                let dk = -(7.0 / 3.0) * q * (1.0 - q / 2.0).powi(5) * (5.0 * q + 2.0);
                m -= (i * i) as f64 * alpha / h_over_dx * dk / r;
            }
        }
    }
    m
}

#[test]
fn divergence_of_a_linear_field_is_its_trace_away_from_the_seam() {
    let c = cloud::<2>(48, 1.3, 0.01, 0.0);
    // u = G r with tr G = 0.7; only particles whose neighbourhood does not cross the periodic
    // seam see a linear field.
    let g = nalgebra::Matrix2::new(0.3, -1.1, 0.8, 0.4);
    let u: Vec<Vect<2>> = c.pos.iter().map(|r| g * r).collect();
    let mut div = vec![0.0; u.len()];
    divergence(&c.pairs, c.volume, &u, &mut div);
    let margin = 2.0 * c.kernel.h;
    let worst = c
        .pos
        .iter()
        .zip(&div)
        .filter(|(r, _)| r.iter().all(|x| *x > margin && *x < 1.0 - margin))
        .map(|(_, d)| (d - 0.7).abs() / 0.7)
        .fold(0.0, f64::max);
    let moment_error = (lattice_moment_2d(1.3) - 1.0).abs();
    println!("linear divergence worst relative error {worst:.4e}, lattice moment error {moment_error:.4e}");
    // The whole error is the lattice second moment's departure from the identity (−1.63% at
    // h = 1.3 L0): the operator itself adds nothing.
    assert!(
        (worst - moment_error).abs() < 1e-10,
        "{worst} vs {moment_error}"
    );
    assert!(worst < 0.02);
}

#[test]
fn corrected_divergence_of_a_linear_field_is_its_trace_on_a_disordered_set() {
    // The kernel-gradient correction makes the first moment the identity at every particle, so
    // the lattice's −1.63% (and a disordered set's scatter) leave the divergence of u = G r.
    for &jitter in &[0.0, 0.03] {
        let c = cloud::<2>(48, 1.3, 0.01, jitter);
        let g = nalgebra::Matrix2::new(0.3, -1.1, 0.8, 0.4);
        let u: Vec<Vect<2>> = c.pos.iter().map(|r| g * r).collect();
        let (mut raw, mut cor) = (vec![0.0; u.len()], vec![0.0; u.len()]);
        let mut l = Vec::new();
        gradient_correction(&c.pairs, c.volume, &mut l);
        divergence(&c.pairs, c.volume, &u, &mut raw);
        corrected_divergence(&c.pairs, c.volume, &l, &u, &mut cor);
        let margin = 2.0 * c.kernel.h;
        let inside = |r: &Vect<2>| r.iter().all(|x| *x > margin && *x < 1.0 - margin);
        let worst = |d: &[f64]| {
            c.pos
                .iter()
                .zip(d)
                .filter(|(r, _)| inside(r))
                .map(|(_, d)| (d - 0.7).abs() / 0.7)
                .fold(0.0, f64::max)
        };
        let (w_raw, w_cor) = (worst(&raw), worst(&cor));
        println!("jitter {jitter}: raw worst {w_raw:.3e}, corrected worst {w_cor:.3e}");
        assert!(w_cor < 1e-10, "corrected divergence off by {w_cor}");
        assert!(
            w_raw > 0.015,
            "the raw divergence should show its lattice error: {w_raw}"
        );
    }
}

#[test]
fn pressure_gradient_of_a_smooth_field_in_both_forms() {
    for &jitter in &[0.0, 0.03] {
        let c = cloud::<2>(48, 1.3, 0.01, jitter);
        let p: Vec<f64> = c
            .pos
            .iter()
            .map(|r| (2.0 * PI * r[0]).sin() * (2.0 * PI * r[1]).cos())
            .collect();
        let exact: Vec<f64> = c
            .pos
            .iter()
            .flat_map(|r| {
                let (x, y) = (2.0 * PI * r[0], 2.0 * PI * r[1]);
                [2.0 * PI * x.cos() * y.cos(), -2.0 * PI * x.sin() * y.sin()]
            })
            .collect();
        for form in [GradientForm::Difference, GradientForm::Symmetric] {
            let mut g = vec![Vect::<2>::zeros(); p.len()];
            pressure_gradient(&c.pairs, c.volume, 1.0, form, &p, &mut g);
            let flat: Vec<f64> = g.iter().flat_map(|v| [v[0], v[1]]).collect();
            let e = rel_l2(&flat, &exact);
            println!("jitter {jitter} {form:?}: relative L2 error {e:.3e}");
            // Symmetric forms carry an O(p/h) error on a disordered set (physics.md).
            // On the lattice the error is the 1.6% second-moment error plus resolution. On a
            // disordered set the symmetric form adds an O(p·jitter/h) error (it is not exact for
            // a constant): the reason the difference form is the default.
            if jitter == 0.0 || form == GradientForm::Difference {
                assert!(e < 0.03, "{form:?} jitter {jitter}: {e}");
            } else {
                assert!(
                    e > 0.1,
                    "{form:?} on a disordered set should show its known error: {e}"
                );
            }
        }
    }
}

/// The symmetric renormalised Laplacian and the consistent one (matrix plus deferred defect)
/// of each component of `u`, flattened as [i][component].
fn both_laplacians(c: &Cloud<2>, u: &[Vect<2>]) -> (Vec<f64>, Vec<f64>) {
    let n = u.len();
    let mut sym = vec![0.0; 2 * n];
    for k in 0..2 {
        let f: Vec<f64> = u.iter().map(|v| v[k]).collect();
        for (i, l) in laplacian(c, &f, true).into_iter().enumerate() {
            sym[2 * i + k] = l;
        }
    }
    let (mut l, mut corr, mut b) = (Vec::new(), vec![1.0; n], Vec::new());
    gradient_correction(&c.pairs, c.volume, &mut l);
    laplacian_correction(&c.pairs, c.volume, &mut corr);
    laplacian_tensor(&c.pairs, c.volume, &corr, &mut b);
    let mut grad = vec![nalgebra::Matrix2::zeros(); n];
    corrected_velocity_gradient(&c.pairs, c.volume, &l, u, &mut grad);
    let mut defect = vec![Vect::<2>::zeros(); n];
    laplacian_moment_defect(&c.pairs, c.volume, &b, Some(&corr), &grad, u, &mut defect);
    let cons = (0..2 * n).map(|k| sym[k] + defect[k / 2][k % 2]).collect();
    (sym, cons)
}

#[test]
fn the_consistent_laplacian_is_exact_for_quadratics_on_a_sheared_lattice() {
    // A lattice sheared by 0.4 keeps its inversion symmetry (no first moment) but its second
    // moment is anisotropic: the scalar renormalisation fixes only its trace, so the symmetric
    // matrix misses the Hessian's anisotropic part (measured 0.29% at h = 1.5 L0: a smooth
    // kernel's lattice sums are nearly isotropic). A SAOS run's lattice shears like this.
    let base = cloud::<2>(32, 1.5, 0.01, 0.0);
    let shear = 0.4;
    let pos: Vec<Vect<2>> = base
        .pos
        .iter()
        .map(|r| Vect::<2>::new(r[0] + shear * r[1], r[1]))
        .collect();
    // A box large enough that nothing wraps: only particles away from the hull are checked.
    let domain = PeriodicBox::new(Vect::<2>::repeat(3.0));
    let kernel = WendlandC4::<2>::new(1.5 * base.l0);
    let pairs = pairs_of(&domain, kernel.h, &pos);
    let c = Cloud {
        domain,
        pos,
        l0: base.l0,
        volume: base.volume,
        kernel,
        pairs,
    };
    let (hxx, hxy, hyy) = (1.3, -0.7, 0.9);
    let u: Vec<Vect<2>> = c
        .pos
        .iter()
        .map(|r| {
            let q = 0.5 * (hxx * r[0] * r[0] + 2.0 * hxy * r[0] * r[1] + hyy * r[1] * r[1]);
            Vect::<2>::new(q + 0.3 * r[0], r[1] * r[1] - 2.0 * r[0])
        })
        .collect();
    let exact = [hxx + hyy, 2.0];
    let (sym, cons) = both_laplacians(&c, &u);
    let margin = 2.5 * c.kernel.h;
    let inside: Vec<usize> = (0..u.len())
        .filter(|&i| base.pos[i].iter().all(|x| *x > margin && *x < 1.0 - margin))
        .collect();
    let worst = |l: &[f64]| {
        inside
            .iter()
            .flat_map(|&i| (0..2).map(move |k| (l[2 * i + k] - exact[k]).abs() / exact[k]))
            .fold(0.0, f64::max)
    };
    let (w_sym, w_cons) = (worst(&sym), worst(&cons));
    println!("shear {shear}: symmetric worst {w_sym:.3e}, consistent worst {w_cons:.3e}");
    assert!(
        w_sym > 1e-3,
        "the symmetric matrix should show the anisotropy: {w_sym}"
    );
    assert!(w_cons < 1e-9, "consistent Laplacian off by {w_cons}");
}

#[test]
fn the_consistent_laplacian_is_accurate_on_a_disordered_set() {
    // On a disordered set the symmetric matrix's error is its first moment Σ_j V F_ij r_ij
    // times ∇f: O(jitter/L0), so it does not fall with resolution. The consistent Laplacian
    // leaves only the gradient's own error times that moment, O(jitter²).
    for &jitter in &[0.0, 0.03, 0.1] {
        let c = cloud::<2>(48, 1.5, 0.01, jitter);
        let u: Vec<Vect<2>> = c
            .pos
            .iter()
            .map(|r| Vect::<2>::new(product_of_sines(r), (2.0 * PI * r[0]).cos()))
            .collect();
        let exact: Vec<f64> = u
            .iter()
            .flat_map(|v| [-8.0 * PI * PI * v[0], -4.0 * PI * PI * v[1]])
            .collect();
        let (sym, cons) = both_laplacians(&c, &u);
        let (e_sym, e_cons) = (rel_l2(&sym, &exact), rel_l2(&cons, &exact));
        println!("jitter {jitter}: symmetric L2 {e_sym:.3e}, consistent L2 {e_cons:.3e}");
        if jitter == 0.0 {
            // On the square lattice both are exact for quadratics: they agree.
            assert!((e_cons - e_sym).abs() < 1e-6, "{e_cons} against {e_sym}");
        } else {
            assert!(e_cons < 0.1 * e_sym, "{e_cons} against {e_sym}");
        }
    }
}

#[test]
fn shifting_by_the_largest_speed_moves_particles_at_rest_as_if_they_ran_at_it() {
    use rheo::engine::settings::{ShiftSpeed, Shifting};
    use rheo::engine::shifting::{shift_vectors, ShiftInput};
    let c = cloud::<2>(24, 1.3, 0.01, 0.05);
    // A shear that leaves the half 1/2 < x < 1 of the box at rest.
    let vel: Vec<Vect<2>> = c
        .pos
        .iter()
        .map(|r| Vect::<2>::new(0.0, (2.0 * PI * r[0]).sin().max(0.0)))
        .collect();
    let u_max = vel.iter().map(|u| u.norm()).fold(0.0, f64::max);
    let shifts = |speed: ShiftSpeed, vel: &[Vect<2>]| {
        let cfg = Shifting {
            speed,
            max_fraction_of_h: 1.0,
            ..Shifting::default()
        };
        let input = ShiftInput {
            pairs: &c.pairs,
            volume: c.volume,
            h: c.kernel.h,
            w_l0: c.kernel.w(c.l0),
            dt: 1e-3,
            vel,
            cfg: &cfg,
            surface: None,
        };
        let mut out = vec![Vect::<2>::zeros(); vel.len()];
        shift_vectors(&input, &mut out);
        out
    };
    let own = shifts(ShiftSpeed::Particle, &vel);
    let max = shifts(ShiftSpeed::Max, &vel);
    let uniform = shifts(
        ShiftSpeed::Particle,
        &vec![Vect::<2>::new(u_max, 0.0); vel.len()],
    );
    let mut at_rest = 0;
    for i in 0..vel.len() {
        assert!((max[i] - uniform[i]).norm() <= 1e-15 * c.l0, "particle {i}");
        assert!(
            max[i].norm() > 0.0,
            "the jittered set needs a shift everywhere"
        );
        if vel[i].norm() == 0.0 {
            at_rest += 1;
            assert_eq!(own[i].norm(), 0.0, "particle {i} at rest");
        }
    }
    assert!(at_rest > 0, "the shear must hold particles at rest");
}

/// The Shepard average (the incremental projection's prediction, `engine/isph/increment.rs`)
/// multiplies a lattice Fourier mode by the kernel's lattice sum λ(k) = Σ_j W(r_j) cos(k·r_j)
/// / Σ_j W(r_j) (the particle's own term included), summed here over the lattice offsets
/// directly: it keeps a smooth pressure to O(h² k²) and damps the checkerboard, which D·G
/// does not see (48², h = 1.5 L0: λ = 0.9919 at k = (2π, 2π), 0.0258 at the lattice's Nyquist).
#[test]
fn the_shepard_average_keeps_a_smooth_field_and_damps_the_checkerboard() {
    let n = 48;
    let c = cloud::<2>(n, 1.5, 0.01, 0.0);
    let lambda = |k: [f64; 2]| {
        let reach = (2.0 * c.kernel.h / c.l0).ceil() as i64;
        let (mut num, mut den) = (0.0, 0.0);
        for a in -reach..=reach {
            for b in -reach..=reach {
                let r = [a as f64 * c.l0, b as f64 * c.l0];
                let w = c.kernel.w((r[0] * r[0] + r[1] * r[1]).sqrt());
                num += w * (k[0] * r[0] + k[1] * r[1]).cos();
                den += w;
            }
        }
        num / den
    };
    let w0 = c.kernel.w(0.0);
    let mut out = vec![0.0; c.pos.len()];
    let k = 2.0 * PI;
    let smooth: Vec<f64> = c
        .pos
        .iter()
        .map(|r| (k * r[0]).sin() * (k * r[1]).cos())
        .collect();
    let cb: Vec<f64> = (0..c.pos.len())
        .map(|i| if (i % n + i / n) % 2 == 0 { 1.0 } else { -1.0 })
        .collect();
    let nyquist = PI / c.l0;
    for (label, f, lam) in [
        ("constant", vec![0.7; c.pos.len()], 1.0),
        ("sin 2πx cos 2πy", smooth, lambda([k, k])),
        ("checkerboard", cb, lambda([nyquist, nyquist])),
    ] {
        shepard_average(&c.pairs, w0, &f, &mut out);
        let expected: Vec<f64> = f.iter().map(|v| v * lam).collect();
        let e = rel_l2(&out, &expected);
        println!("{label}: λ = {lam:.6}, relative L2 against λ f {e:.2e}");
        assert!(e < 1e-12, "{label}: {e}");
    }
    let (lam_smooth, lam_cb) = (lambda([k, k]), lambda([nyquist, nyquist]));
    assert!(
        1.0 - lam_smooth < 0.01,
        "smooth mode kept: λ = {lam_smooth}"
    );
    assert!(lam_cb.abs() < 0.05, "checkerboard damped: λ = {lam_cb}");
}

/// The fourth-order viscous correction: a Laplacian exact for quadratics sees the shear wave
/// sin(2πy) of the bundled SAOS box (48², h = 1.5 L0) as −k²(1 − δ), δ = 0.2064% from the
/// lattice symbol 1 − C Σ_j F_j (1 − cos k·r_j)/k² with F = −W′/r (a sum over the lattice in
/// Python, independent of this code; the operator's η² = 0.01 h² in F's denominator moves it by
/// 0.3%, hence the 1% tolerance); L u − γh² L(L u) with the kernel's γh² must leave under 0.005%
/// (the symbol predicts 0.0011%), and on a jittered set still cut it tenfold.
#[test]
fn the_fourth_order_correction_removes_the_smooth_modes_viscosity_deficit() {
    use rheo::engine::consistent_laplacian::fourth_order_coefficient;
    for &jitter in &[0.0, 0.03] {
        let c = cloud::<2>(48, 1.5, 0.01, jitter);
        let (gamma_h2, _) = fourth_order_coefficient(&c.kernel, c.l0);
        let k2 = 4.0 * PI * PI;
        let u: Vec<Vect<2>> = c
            .pos
            .iter()
            .map(|r| Vect::<2>::new((2.0 * PI * r[1]).sin(), 0.0))
            .collect();
        let (_, lap) = both_laplacians(&c, &u);
        let lap_u: Vec<Vect<2>> = (0..u.len())
            .map(|i| Vect::<2>::new(lap[2 * i], lap[2 * i + 1]))
            .collect();
        let (_, lap2) = both_laplacians(&c, &lap_u);
        // The deficit of the mode's amplitude under an operator, by projection on the mode.
        let deficit = |l: &dyn Fn(usize) -> f64| {
            let num: f64 = (0..u.len()).map(|i| l(i) * u[i][0]).sum();
            let den: f64 = u.iter().map(|v| -k2 * v[0] * v[0]).sum();
            1.0 - num / den
        };
        let plain = deficit(&|i| lap[2 * i]);
        let fourth = deficit(&|i| lap[2 * i] - gamma_h2 * lap2[2 * i]);
        println!("jitter {jitter}: deficit {plain:.4e}, corrected {fourth:.4e}");
        if jitter == 0.0 {
            assert!((plain - 2.064e-3).abs() < 0.02e-3, "{plain}");
            assert!(fourth.abs() < 5e-5, "{fourth}");
        } else {
            assert!(fourth.abs() < 0.1 * plain.abs(), "{fourth} against {plain}");
        }
    }
}
