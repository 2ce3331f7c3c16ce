//! The memory and time of loading a robot file against its size: serial URDF chains
//! of 8, 64 and 512 moving joints (512 is the default limit), 4 000 links on fixed
//! joints, a file of 16 MiB (the size limit) of unknown elements, which the XML node
//! limit refuses, and a 40 MiB file, which the size limit refuses before parsing.
//!
//! Memory: before the timings, one load of each file under a counting allocator
//! prints the peak of the bytes held during the load and the bytes the model keeps.
//! Time: criterion medians of a load from a string (`Model::load_urdf_str`).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use invariance_robot::{LoadOptions, Model};
use std::alloc::{GlobalAlloc, Layout, System};
use std::hint::black_box;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static HELD: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let held = HELD.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
        PEAK.fetch_max(held, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        HELD.fetch_sub(layout.size(), Ordering::Relaxed);
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        HELD.fetch_sub(layout.size(), Ordering::Relaxed);
        let held = HELD.fetch_add(new_size, Ordering::Relaxed) + new_size;
        PEAK.fetch_max(held, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

const INERTIAL: &str = r#"<inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;

/// A URDF chain of `joints` joints of kind `kind` with visual elements on every link.
fn chain(joints: usize, kind: &str) -> String {
    let mut s = String::from("<robot name=\"chain\"><link name=\"l0\"/>\n");
    for i in 1..=joints {
        s += &format!(
            "<link name=\"l{i}\">{INERTIAL}<visual><geometry><box size=\"0.1 0.1 0.1\"/></geometry></visual></link>\n\
             <joint name=\"j{i}\" type=\"{kind}\"><parent link=\"l{}\"/><child link=\"l{i}\"/><origin xyz=\"0 0 0.1\" rpy=\"0.1 0 0\"/><axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"1\"/></joint>\n",
            i - 1
        );
    }
    s + "</robot>"
}

/// A chain of one revolute joint followed by `links` fixed joints.
fn fixed_links(links: usize) -> String {
    let text = chain(links, "fixed");
    text.replacen("type=\"fixed\"", "type=\"revolute\"", 1)
}

/// `bytes` of unknown elements around a one-joint robot.
fn padded(bytes: usize) -> String {
    let mut s = chain(1, "revolute").replace("</robot>", "");
    let element = "<gazebo/>";
    s.reserve(bytes);
    while s.len() + element.len() + 8 < bytes {
        s += element;
    }
    s + "</robot>"
}

fn files() -> Vec<(String, String)> {
    vec![
        ("chain-8".to_string(), chain(8, "revolute")),
        ("chain-64".to_string(), chain(64, "revolute")),
        ("chain-512".to_string(), chain(512, "revolute")),
        ("fixed-4000".to_string(), fixed_links(4000)),
        ("unknown-16MiB".to_string(), padded(16 << 20)),
        ("unknown-40MiB".to_string(), padded(40 << 20)),
    ]
}

fn memory(files: &[(String, String)]) {
    let options = LoadOptions::default();
    println!("file, bytes, result, peak bytes held during the load, bytes kept by the model");
    for (name, text) in files {
        let before = HELD.load(Ordering::Relaxed);
        PEAK.store(before, Ordering::Relaxed);
        let result = Model::load_urdf_str(text, &options);
        let peak = PEAK.load(Ordering::Relaxed) - before;
        let kept = HELD.load(Ordering::Relaxed) - before;
        let outcome = match &result {
            Ok(loaded) => format!("{} joints", loaded.model.dof()),
            Err(e) => format!("error: {e}"),
        };
        drop(result);
        println!("{name}, {}, {outcome}, {peak}, {kept}", text.len());
    }
}

fn load(c: &mut Criterion) {
    let files = files();
    memory(&files);
    let options = LoadOptions::default();
    let mut group = c.benchmark_group("load_urdf_str");
    group.sample_size(10);
    for (name, text) in &files {
        group.bench_with_input(BenchmarkId::from_parameter(name), text, |b, text| {
            b.iter(|| Model::load_urdf_str(black_box(text), &options).is_ok())
        });
    }
    group.finish();
}

criterion_group!(benches, load);
criterion_main!(benches);
