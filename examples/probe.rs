use rheo::engine::domain::{PeriodicBox, Vect};
use rheo::engine::isph::{Fluid, Simulation};
use rheo::engine::settings::{GradientForm, SolverSettings};
use rheo::scenes::{lattice::lattice, taylor_green};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let re: f64 = args[1].parse().unwrap();
    let n: usize = args[2].parse().unwrap();
    let form = match args[3].as_str() { "d" => GradientForm::Difference, _ => GradientForm::Symmetric };
    let tend: f64 = args[4].parse().unwrap();
    let domain = PeriodicBox::new(Vect::<2>::new(1.0, 1.0));
    let (pos, l0) = lattice(&domain, [n, n]);
    let nu = 1.0 / re;
    let mut s = SolverSettings::default();
    s.pressure_gradient = form; if std::env::var("JAC").is_ok() { s.preconditioner = rheo::engine::linear_solve::Preconditioner::Jacobi; }
    let mut sim = Simulation::new(domain, pos, l0, 1.3 * l0, Fluid { density: 1.0, viscosity: nu }, s, vec![]);
    sim.vel = sim.pos.iter().map(|r| taylor_green::velocity(r, 1.0, 1.0)).collect();
    let e0 = sim.kinetic_energy();
    let b = taylor_green::decay_rate(nu, 1.0);
    let mut k = 0; let mut ppe = 0; let mut vi = 0;
    let t0 = std::time::Instant::now();
    while sim.t < tend {
        let dt = sim.limits(1.0).min();
        let r = sim.step(dt).unwrap();
        ppe += r.ppe_iterations; vi += r.viscous_iterations;
        k += 1;
        if k % 25 == 0 { println!("t={:.4} E/E0={:.5} exact={:.5} umax={:.4} exact={:.4} ppe={} visc={}", sim.t, sim.kinetic_energy()/e0, (2.0*b*sim.t).exp(), sim.u_max(), (b*sim.t).exp(), r.ppe_iterations, r.viscous_iterations); }
    }
    let wall = t0.elapsed().as_secs_f64();
    println!("steps {k} wall {wall:.2} us/ps {:.3} ppe_mean {:.1} visc_mean {:.1} timers {:?}", wall*1e6/(k as f64*(n*n) as f64), ppe as f64/k as f64, vi as f64/k as f64, sim.timers);
}
