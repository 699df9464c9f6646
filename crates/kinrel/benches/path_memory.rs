//! Memory a path analysis keeps per point: the SOFM arm (`examples/sofm-6dof-normal.toml`,
//! exact model) along its Eq. 27 path, densified to 200 points (each segment of the study's
//! 10-point path cut into 22, inverse kinematics from the previous point), analysed by FORM and
//! by SOFM alone. A counting global allocator measures the bytes the returned
//! `PathReliability` holds (live after the run, less live before) and the peak during the run;
//! printed per point. Not a criterion benchmark: `cargo bench -p kinrel --bench path_memory`.
#![allow(unsafe_code)] // the counting allocator: GlobalAlloc is an unsafe trait

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use kinrel::analysis::reliability::{Method, analyze_path};
use kinrel::reliability::context::RunContext;
use kinrel::study::Study;

/// The system allocator, counting the bytes live and their peak.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is forwarded to the system allocator unchanged; only counters are added.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let n = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
        PEAK.fetch_max(n, Ordering::Relaxed);
        // SAFETY: the caller's layout, as GlobalAlloc::alloc requires.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        // SAFETY: `ptr` was allocated by `alloc` above with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn main() {
    let s = Study::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/sofm-6dof-normal.toml"))
        .expect("example loads");
    let mut path = s.tool_path.clone().expect("the study has a path");
    let cut = 22;
    let pts = path.points.clone();
    path.points = pts
        .windows(2)
        .flat_map(|w| (0..cut).map(move |k| w[0] + (w[1] - w[0]) * (f64::from(k) / f64::from(cut))))
        .chain(pts.last().copied())
        .collect();
    path.t = None;
    let n = path.points.len();
    println!("path memory, {n} points, sofm-6dof-normal (exact model)");
    for methods in [vec![Method::Form], vec![Method::Sofm], vec![Method::Form, Method::Sofm]] {
        let before = LIVE.load(Ordering::Relaxed);
        PEAK.store(before, Ordering::Relaxed);
        let r = analyze_path(&s.scenario, &path, &methods, &s.settings, &RunContext::new()).expect("path runs");
        let kept = LIVE.load(Ordering::Relaxed) - before;
        let peak = PEAK.load(Ordering::Relaxed) - before;
        let names: Vec<&str> = methods.iter().map(|m| m.name()).collect();
        println!(
            "{:<10} kept {:>8.1} KB a point, peak {:>8.1} KB a point ({} points)",
            names.join(","),
            kept as f64 / n as f64 / 1000.0,
            peak as f64 / n as f64 / 1000.0,
            r.points.len()
        );
        drop(r);
    }
}
