//! Thread safety of the public types, checked at compile time: the models, options and results
//! that the parallel code (the chunked Monte Carlo, workspace maps, the fuzzy searches) shares
//! between threads or sends from one to another are `Send + Sync`, and `Clone` where they derive
//! it.
//!
//! Reference: the trait bounds themselves. A type that stops meeting them (an `Rc` or a `Cell`
//! added to a field, say) fails to compile this file; there are no numbers and no tolerances.

use kinrel::Error;
use kinrel::analysis::reliability::{PathReliability, PoseReliability, Settings};
use kinrel::analysis::report::MethodResult;
use kinrel::analysis::scenario::Scenario;
use kinrel::mechanism::Chain;
use kinrel::propagation::PointModel;
use kinrel::propagation::exact::ExactModel;
use kinrel::propagation::inputs::Inputs;
use kinrel::propagation::linear::LinearModel;
use kinrel::propagation::parallel::{Parallel, ParallelModel};
use kinrel::reliability::form::{FormOptions, FormSolution};
use kinrel::reliability::fuzzy::{FuzzyOptions, FuzzyResult};
use kinrel::reliability::mcs::{McsOptions, McsResult};
use kinrel::reliability::methods::{Form, Fosm, FosmScalar, Mcs, Sofm};
use kinrel::reliability::result::{FormResult, FosmResult, FosmScalarResult, SofmResult};
use kinrel::study::Study;
use kinrel::uncertainty::distribution::{Distribution, MomentFamily};
use kinrel::uncertainty::johnson::Johnson;
use kinrel::uncertainty::maxent::MaxEntropy;

fn send_sync_clone<T: Send + Sync + Clone>() {}

fn send_sync<T: Send + Sync>() {}

// The chain and the pose-error models are evaluated by reference from every worker thread.
#[test]
fn models_are_send_sync_and_clone() {
    send_sync_clone::<Chain>();
    send_sync_clone::<ExactModel>();
    send_sync_clone::<LinearModel>();
    send_sync_clone::<Parallel>();
    send_sync_clone::<ParallelModel>();
    send_sync_clone::<Inputs>();
    send_sync_clone::<Study>();
    send_sync_clone::<Scenario>();
    send_sync_clone::<PointModel>();
}

// Distributions are shared across threads by the parallel Monte Carlo.
#[test]
fn distributions_are_send_and_sync() {
    fn check<T: Send + Sync + Clone>() {}
    check::<Distribution>();
    check::<MomentFamily>();
}

// The fitted families behind `Distribution`, also built once and sampled from every thread.
#[test]
fn fitted_families_are_send_sync_and_clone() {
    send_sync_clone::<Johnson>();
    send_sync_clone::<MaxEntropy>();
}

// Options are read by every worker; results are built on one thread and returned from another.
#[test]
fn options_and_results_are_send_sync_and_clone() {
    send_sync_clone::<McsOptions>();
    send_sync_clone::<FormOptions>();
    send_sync_clone::<FuzzyOptions>();
    send_sync_clone::<Settings>();
    send_sync_clone::<McsResult>();
    send_sync_clone::<FormResult>();
    send_sync_clone::<FormSolution>();
    send_sync_clone::<FosmResult>();
    send_sync_clone::<FosmScalarResult>();
    send_sync_clone::<SofmResult>();
    send_sync_clone::<FuzzyResult>();
    send_sync_clone::<MethodResult>();
    send_sync_clone::<PoseReliability>();
    send_sync_clone::<PathReliability>();
}

// The methods are plain settings: shareable and copyable.
#[test]
fn methods_are_send_sync_and_clone() {
    send_sync_clone::<Mcs>();
    send_sync_clone::<Fosm>();
    send_sync_clone::<FosmScalar>();
    send_sync_clone::<Form>();
    send_sync_clone::<Sofm>();
}

// An error found on a worker thread is carried back to the caller (`Error` is not `Clone`).
#[test]
fn errors_are_send_and_sync() {
    send_sync::<Error>();
}
