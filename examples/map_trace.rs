//! One launch of the built-in default sweep on both cavity models, step by step (how the
//! discrepancies of docs/model.md "Cavity map" were traced):
//! `cargo run --release --example map_trace -- 0.044 55 p3_driveshaft` (cavity radius [m],
//! half-cone angle [deg], placement). Prints, per step, both models' speed, engine speed,
//! torque into one cavity, tilt, cr, efficiency, motor torque, motor-alone flag, cavity and
//! step statuses; then the map evaluated at the exact model's operating points against the
//! solver there (`<<<` where the statuses differ). CPU backend.

use tcvt::batch::{Job, Solver};
use tcvt::physics::OperatingPoint;
use tcvt::vehicle::launch::{run_launches, CavityModel, LaunchCase};
use tcvt::vehicle::Vehicle;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 4 {
        return Err("usage: map_trace RADIUS_M CONE_DEG PLACEMENT (a design of sweeps/default.toml)".into());
    }
    let (r, cone): (f64, f64) = (args[1].parse()?, args[2].parse()?);
    let place = &args[3];
    let spec = tcvt::sweep::default_spec()?;
    let vehicle = Vehicle::default();
    let case = (0..spec.total)
        .map(|i| spec.design(i))
        .filter(|g| {
            (g.design.geometry.cavity_radius - r).abs() < 1e-9
                && (g.design.geometry.half_cone_angle_deg - cone).abs() < 1e-9
                && g.powertrain.placement.to_string() == *place
        })
        .find_map(|g| {
            spec.launches
                .iter()
                .find_map(|l| tcvt::sweep::runner::launch_case(&spec, &vehicle, &g, l))
        })
        .ok_or_else(|| format!("no launch of R {r} m, cone {cone}°, {place} in the default sweep"))?;
    let solver = Solver::cpu();
    let cases = [
        LaunchCase {
            cavity: CavityModel::Exact,
            ..case.clone()
        },
        LaunchCase {
            cavity: CavityModel::Map,
            ..case.clone()
        },
    ];
    let o = run_launches(&solver, &cases)?;
    let (e, m) = (&o[0], &o[1]);
    let map = m.map.as_ref().expect("the map case has its map");
    println!(
        "t s | v km/h e m | w_eng rad/s e m | T_cav N·m e m | θ ° e m | cr e m | η e m | T_m N·m e m \
         | alone e m | cavity e m | step e m"
    );
    for (x, y) in e.series.steps.iter().zip(&m.series.steps) {
        println!(
            "{:.2} | {:.3} {:.3} | {:.1} {:.1} | {:.4} {:.4} | {:.4} {:.4} | {:.5} {:.5} | {:.5} {:.5} \
             | {:.2} {:.2} | {} {} | {} {} | {} {}",
            x.time,
            x.speed * 3.6,
            y.speed * 3.6,
            x.engine_speed,
            y.engine_speed,
            x.cavity_torque,
            y.cavity_torque,
            x.theta.to_degrees(),
            y.theta.to_degrees(),
            x.cr,
            y.cr,
            x.cvt_efficiency,
            y.cvt_efficiency,
            x.motor_torque,
            y.motor_torque,
            x.motor_alone,
            y.motor_alone,
            x.cavity_status,
            y.cavity_status,
            x.step_status.as_str(),
            y.step_status.as_str()
        );
    }
    let rt = case.vehicle.driveline.input_reduction_ratio;
    let jobs: Vec<Job> = e
        .series
        .steps
        .iter()
        .map(|x| Job {
            design: 0,
            point: OperatingPoint {
                theta: x.theta,
                input_speed: rt * x.engine_speed,
                input_torque: x.cavity_torque,
                ..Default::default()
            },
        })
        .collect();
    let solved = solver.solve(&[case.design], &jobs)?;
    println!("\nmap against the solver at the exact model's operating points");
    println!("t s | θ ° | ω_in rad/s | T N·m | solver: status cr η | map: status cr η");
    for (x, (j, s)) in e.series.steps.iter().zip(jobs.iter().zip(&solved)) {
        let me = map.eval(&j.point);
        println!(
            "{:.2} | {:.4} | {:.1} | {:.4} | {} {:.5} {:.5} | {} {:.5} {:.5}{}",
            x.time,
            j.point.theta.to_degrees(),
            j.point.input_speed,
            j.point.input_torque,
            s.status,
            s.cr,
            s.efficiency,
            me.status,
            me.cr,
            me.efficiency,
            if me.status != s.status { " <<<" } else { "" }
        );
    }
    println!(
        "\nmotor alone until [km/h]: exact {:?}, map {:?}; status exact {}, map {}",
        e.summary.motor_alone_until_kmh,
        m.summary.motor_alone_until_kmh,
        e.summary.status.as_str(),
        m.summary.status.as_str()
    );
    Ok(())
}
