use tcvt::design::Design;
use tcvt::physics::cam::normal_loads;
use tcvt::physics::contact::{equivalent_modulus, hertz};
use tcvt::physics::geometry::{cavity_geometry, Attitude};
use tcvt::physics::kinematics::input_contact;
use tcvt::physics::lubricant::film_thickness;
use tcvt::physics::traction::{spin_pole_radius, traction, ContactState, Rule};
fn main() {
    let d = Design::default();
    let g = cavity_geometry(&d, Attitude::default()).unwrap();
    let t: f64 = std::env::args().nth(1).unwrap().parse().unwrap();
    let (qe, _) = normal_loads(&d, &g, t);
    let ep = equivalent_modulus(210e9, 0.3, 210e9, 0.3);
    let h = hertz(qe, g.input.rx, g.input.ry, ep);
    for &s in &[0.0, 1e-3, 1e-2, 0.05, 0.1, 0.3, 0.6, 1.0] {
        let k = input_contact(&g, 0.04, 300.0, s);
        let film = film_thickness(&d.lubricant, k.mean_speed, g.input.rx, qe, ep, h.k);
        let st = ContactState {
            a: h.a,
            b: h.b,
            p0: h.p0,
            film,
            v_slip: k.v_slip,
            v_side: k.v_side,
            omega_spin: k.omega_spin,
        };
        let tr = traction(&d.lubricant, &st, &Rule::default());
        let tin = g.input.height() * tr.fx + tr.mz * g.input.z.x;
        println!(
            "s={s:<6} fx={:<10.4} mz={:<10.3e} T_roller={:<10.4} want {:.4}  pole {:.3} film {:.3e}",
            tr.fx,
            tr.mz,
            tin,
            t / 2.0,
            spin_pole_radius(&st),
            film
        );
    }
}
