//! Print a launch's time series as CSV (a quick look without a Parquet reader):
//! `cargo run --example launch_dump -- p4_wheels 0.1 [preload_N]`.

use tcvt::batch::Solver;
use tcvt::vehicle::launch::{run_launches, LaunchCase};
use tcvt::vehicle::Placement;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let placement: Placement = args.get(1).map_or("p4_wheels", |s| s.as_str()).parse()?;
    let dt: f64 = args.get(2).map_or(Ok(0.1), |s| s.parse())?;
    let mut case = LaunchCase {
        dt,
        ..LaunchCase::paper(placement)
    };
    if let Some(p) = args.get(3) {
        case.design.cam.preload = p.parse()?;
    }
    let o = run_launches(&Solver::cpu(), &[case])?;
    println!("t,v_kmh,w_eng_rpm,T_eng,Tm,Tm_need,Tm_avail,theta_deg,ratio,cr,eff,T_cav,clutch_slip,deficit,cavity,step,iters,alone");
    for r in &o[0].series.steps {
        println!(
            "{:.2},{:.2},{:.0},{:.2},{:.2},{:.2},{:.2},{:.3},{:.4},{:.4},{:.4},{:.3},{:.4},{:.3e},{},{},{},{}",
            r.time,
            r.speed * 3.6,
            r.engine_speed * 30.0 / std::f64::consts::PI,
            r.engine_torque,
            r.motor_torque,
            r.motor_needed_torque,
            r.motor_available_torque,
            r.theta.to_degrees(),
            r.ratio,
            r.cr,
            r.cvt_efficiency,
            r.cavity_torque,
            r.clutch_slip,
            r.wheel_torque_deficit,
            r.cavity_status,
            r.step_status.as_str(),
            r.iterations,
            r.motor_alone
        );
    }
    eprintln!("{:#?}", o[0].summary);
    Ok(())
}
