//! The datasets: regenerating the committed bags gives the sha256 recorded in
//! datasets/manifest.toml and the committed bytes; every recipe, committed or not, loads;
//! a digest that differs fails the build and `--update` records the new one.

mod sim_support;

use airfar::sim::dataset::{bag_file, read_manifest};
use airfar::sim::files::sha256_file;
use airfar::sim::flight::read_flight_file;
use airfar::sim::record::check_route;
use airfar::sim::world::load_world_in;
use airfar::sim::Raycaster;
use sim_support::{airfar, assert_refused, datasets};

#[test]
fn committed_datasets_regenerate_to_their_recorded_sha256() {
    let out = tempfile::tempdir().unwrap();
    let out_dir = out.path().to_str().unwrap();
    let run = airfar(
        &sim_support::repo(),
        &["dataset", "build", "--committed", "--out", out_dir],
    );
    assert_eq!(run.code, Some(0), "{}{}", run.stdout, run.stderr);
    let manifest = read_manifest(&datasets().join("manifest.toml")).unwrap();
    let committed: Vec<_> = manifest.datasets.iter().filter(|d| d.commit).collect();
    assert!(committed.len() >= 3);
    let mut total = 0;
    for d in committed {
        let fresh = bag_file(&out.path().join(&d.name), &d.name);
        let kept = bag_file(&datasets().join(&d.name), &d.name);
        assert_eq!(sha256_file(&fresh).unwrap(), d.sha256, "{}", d.name);
        assert_eq!(
            sha256_file(&kept).unwrap(),
            d.sha256,
            "the committed {} bag",
            d.name
        );
        let metadata =
            |dir: &std::path::Path| std::fs::read(dir.join(&d.name).join("metadata.yaml")).unwrap();
        assert_eq!(
            metadata(out.path()),
            metadata(&datasets()),
            "{} metadata.yaml",
            d.name
        );
        assert!(
            run.stdout.contains(&format!("{} frames", d.frames)),
            "{}",
            run.stdout
        );
        total += std::fs::metadata(&kept).unwrap().len();
    }
    assert!(
        total < 4_000_000,
        "committed bags stay well under 5 MB: {total} bytes"
    );
    assert!(
        !out.path().join(".airfar-build").exists(),
        "the staging folder is removed"
    );
}

#[test]
fn every_recipe_loads_and_flies_through_free_space() {
    let manifest = read_manifest(&datasets().join("manifest.toml")).unwrap();
    for d in &manifest.datasets {
        let world = load_world_in(&datasets(), &d.recipe.world).unwrap();
        let plan = read_flight_file(&datasets().join(&d.recipe.flight)).unwrap();
        let caster = Raycaster::new(&world).unwrap();
        check_route(&plan, &world, &caster).unwrap_or_else(|e| panic!("{}: {e}", d.name));
        assert!(
            !d.sha256.is_empty() && d.frames > 0,
            "{} has its digest recorded",
            d.name
        );
    }
}

#[test]
fn list_shows_every_dataset_and_the_state_of_its_bag() {
    let run = airfar(&sim_support::repo(), &["dataset", "list"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let manifest = read_manifest(&datasets().join("manifest.toml")).unwrap();
    for d in &manifest.datasets {
        let line = run
            .stdout
            .lines()
            .find(|l| l.starts_with(&d.name))
            .unwrap_or_else(|| panic!("{}", run.stdout));
        if d.commit {
            assert!(
                line.contains("committed") && line.contains(" ok "),
                "{line}"
            );
        }
    }
}

#[test]
fn a_changed_digest_fails_until_updated() {
    let dir = tempfile::tempdir().unwrap();
    let ds = datasets();
    let manifest = format!(
        "[[dataset]]\nname = \"boxes\"\nabout = \"x\"\nframes = 10\ncommit = true\nsha256 = \"{}\"\n\
         [dataset.recipe]\nworld = \"{}\"\nflight = \"{}\"\nsensor = \"lidar\"\nseed = 2\n",
        "0".repeat(64),
        ds.join("worlds/boxes.yaml").display(),
        ds.join("flights/boxes.yaml").display()
    );
    std::fs::write(dir.path().join("manifest.toml"), manifest).unwrap();
    let run = airfar(
        dir.path(),
        &["dataset", "build", "--manifest", "manifest.toml"],
    );
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert!(
        run.stdout.contains("DIFFERS from the manifest"),
        "{}",
        run.stdout
    );
    assert!(
        run.stderr
            .contains("boxes differ from their recorded sha256"),
        "{}",
        run.stderr
    );
    let run = airfar(
        dir.path(),
        &[
            "dataset",
            "build",
            "--manifest",
            "manifest.toml",
            "--update",
        ],
    );
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let run = airfar(
        dir.path(),
        &["dataset", "build", "boxes", "--manifest", "manifest.toml"],
    );
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(run.stdout.trim_end().ends_with(" ok"), "{}", run.stdout);
    let refused = airfar(
        dir.path(),
        &["dataset", "build", "crates", "--manifest", "manifest.toml"],
    );
    assert_refused(
        &refused,
        "manifest.toml: no dataset `crates` (expected one of: boxes)",
    );
}
