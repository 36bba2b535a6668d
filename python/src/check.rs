//! `check`: the structure, the assembled initial pose and the mobility of a robot, as
//! the library reports them to `paratol check --json`.

use paratol::analysis::Robot;
use paratol::kin::{assemble_initial, mobility, Data};
use paratol::report::check::CheckReport;

/// The check report of `robot`; an assembly error (with why, as `check` says it) when
/// the initial pose does not assemble.
pub fn check_report(robot: &Robot) -> paratol::Result<CheckReport> {
    let started = std::time::Instant::now();
    let model = &robot.model;
    let mut data = Data::new(model);
    let init = assemble_initial(model, &mut data);
    if !init.converged {
        return Err(paratol::Error::Assembly {
            path: model.sources.sidecar.clone(),
            message: paratol::report::check_assembly::not_closed(model, &data, &init),
        });
    }
    let mob = mobility(model, &data);
    Ok(paratol::report::check::check_report(
        model,
        &robot.graph,
        &data,
        &init,
        &mob,
        started.elapsed().as_secs_f64(),
    ))
}
