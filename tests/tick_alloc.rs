//! Issue #17, item 4: our part of a closed-loop tick allocates nothing. Every heap allocation
//! made during `Runner::tick` of the default scenario and of the pad carry (streaming, between
//! two hand-overs of records) is made inside Rapier's step: each one's stack is captured and
//! must hold a frame of `rapier3d_f64` (or `parry3d_f64`). What Rapier allocates is printed
//! (`--nocapture`), for the notes: on Rapier 0.36.1, 11 a tick, those of a bare step (README,
//! "Speed"). This file holds a single test, so that no other test thread allocates
//! concurrently.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

use loadshare::run::{CHUNK_TICKS, Runner};
use loadshare::scenario::{CellSpec, load_default, load_file};
use loadshare::summary::SummaryAccumulator;

/// Counts allocations (and reallocations) while `WATCH` is on, and keeps the stack of each.
struct Watching;

static WATCH: AtomicBool = AtomicBool::new(false);
static STACKS: Mutex<Vec<String>> = Mutex::new(Vec::new());

thread_local! {
    /// Set while a stack is being captured: the capture allocates too.
    static CAPTURING: Cell<bool> = const { Cell::new(false) };
}

fn note(size: usize) {
    if WATCH.load(Ordering::Relaxed) && !CAPTURING.with(Cell::get) {
        CAPTURING.with(|c| c.set(true));
        let stack = format!("{size} B\n{}", std::backtrace::Backtrace::force_capture());
        STACKS.lock().unwrap().push(stack);
        CAPTURING.with(|c| c.set(false));
    }
}

// SAFETY: every call is forwarded to the system allocator unchanged.
unsafe impl GlobalAlloc for Watching {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        // SAFETY: forwarded with the caller's layout.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note(new_size);
        // SAFETY: forwarded with the caller's pointer, layout and size.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Watching = Watching;

#[test]
fn a_tick_allocates_only_inside_rapier() {
    // The default (welds, the whole servo), and the pad carry (the friction solve and
    // `feedback = "external"`'s correction).
    let pads = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/scenarios/two_arm_pad_carry.toml");
    let configs = [
        load_default().expect("embedded scenario"),
        load_file(&pads).expect("the pad carry"),
    ];
    for config in &configs {
        watch_ticks(config);
    }
}

/// Ticks `config` past its first hand-over of records, then watches 40 ticks (module docs).
fn watch_ticks(config: &CellSpec) {
    let name = config.name();
    let mut sink = SummaryAccumulator::new(0.0);
    let mut runner = Runner::streaming(config, &mut sink).expect("runner");
    // Past the first hand-over of records (every buffer sized), and clear of the next one.
    let (warm, watched) = (CHUNK_TICKS + 40, 40);
    assert!(warm + watched < 2 * CHUNK_TICKS && warm + watched < config.ticks());
    for _ in 0..warm {
        runner.tick().expect("tick");
    }
    WATCH.store(true, Ordering::Relaxed);
    for _ in 0..watched {
        runner.tick().expect("tick");
    }
    WATCH.store(false, Ordering::Relaxed);
    let stacks = std::mem::take(&mut *STACKS.lock().unwrap());
    let ours: Vec<&String> = stacks
        .iter()
        .filter(|s| !(s.contains("rapier3d_f64::") || s.contains("parry3d_f64::")))
        .collect();
    eprintln!(
        "{name}: {} allocations in {watched} ticks, all inside Rapier's step: {:.1} a tick",
        stacks.len(),
        stacks.len() as f64 / watched as f64
    );
    // A stack without symbols would pass this test by finding no Rapier frame in anything:
    // Rapier's own allocations must be recognised.
    assert!(
        !stacks.is_empty() && ours.len() < stacks.len(),
        "{name}: no allocation was traced to Rapier: are the stacks symbolised?"
    );
    assert!(
        ours.is_empty(),
        "{name}: {} allocations outside Rapier, the first:\n{}",
        ours.len(),
        ours[0]
    );
}
