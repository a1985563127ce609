//! `package://` mesh URIs resolved through every route (issue #14, item 1), end to end through
//! `loadshare inspect`: a ROS-style package tree written in a temporary folder (a
//! `package.xml`, `meshes/cube.stl`), a URDF naming its mesh by `package://`, and the load
//! diagnostics that say whether the mesh was found and, if not, where it was looked for.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

const PKG: &str = "test_description";

/// A URDF with one link whose collision mesh is `package://test_description/meshes/cube.stl`.
fn urdf() -> String {
    format!(
        r#"<robot name="pendulum">
      <link name="base"/>
      <link name="bob">
        <inertial><mass value="1"/>
          <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
        <collision><geometry><mesh filename="package://{PKG}/meshes/cube.stl" scale="0.1 0.1 0.1"/></geometry></collision>
        <visual><geometry><mesh filename="package://{PKG}/meshes/cube.stl" scale="0.1 0.1 0.1"/></geometry>
          <material name="red"><color rgba="1 0 0 1"/></material></visual>
      </link>
      <joint name="swing" type="continuous"><parent link="base"/><child link="bob"/>
        <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/></joint>
    </robot>"#
    )
}

/// A package directory at `dir` (named anything: `package.xml` names the package).
fn package(dir: &Path) {
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    std::fs::write(
        dir.join("package.xml"),
        format!(
            "<?xml version=\"1.0\"?>\n<package format=\"3\">\n  <name>{PKG}</name>\n</package>\n"
        ),
    )
    .unwrap();
    std::fs::write(
        dir.join("meshes/cube.stl"),
        "solid c\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n\
         endloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 0 0 1\nvertex 1 0 0\n\
         vertex 0 1 0\nendloop\nendfacet\nendsolid c\n",
    )
    .unwrap();
}

/// `inspect --urdf urdf --json` with `args` and `env`, the ROS variables cleared otherwise;
/// the diagnostics that mention the mesh.
fn mesh_diagnostics(urdf: &Path, args: &[&str], env: &[(&str, &Path)]) -> Vec<String> {
    mesh_report(urdf, args, env).0
}

/// The same, with the whole `inspect` document.
fn mesh_report(urdf: &Path, args: &[&str], env: &[(&str, &Path)]) -> (Vec<String>, Value) {
    let mut c = Command::new(env!("CARGO_BIN_EXE_loadshare"));
    c.args(["inspect", "--urdf", urdf.to_str().unwrap(), "--json"])
        .args(args)
        .env_remove("ROS_PACKAGE_PATH")
        .env_remove("AMENT_PREFIX_PATH")
        .env_remove("CMAKE_PREFIX_PATH");
    for (k, v) in env {
        c.env(k, v);
    }
    let out = c.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    let diags = doc["diagnostics"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d.to_string())
        .filter(|d| d.contains("cube.stl"))
        .collect();
    (diags, doc)
}

#[test]
fn package_uris_resolve_through_every_route() {
    let root = std::env::temp_dir().join(format!("loadshare-packages-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    // A workspace (the package's directory is not named after it), an install prefix, and a
    // URDF outside both.
    package(&root.join("ws/src/pendulum_pkg"));
    package(&root.join(format!("install/share/{PKG}")));
    let outside = root.join("elsewhere/pendulum.urdf");
    std::fs::create_dir_all(outside.parent().unwrap()).unwrap();
    std::fs::write(&outside, urdf()).unwrap();

    // Nowhere to look: a diagnostic naming the package and the places searched, not an error.
    let d = mesh_diagnostics(&outside, &[], &[]);
    // One for the collision mesh, one for the visual mesh (the same file).
    assert_eq!(d.len(), 2, "{d:?}");
    assert!(
        d[0].contains(&format!("package `{PKG}` not found")) && d[0].contains("searched"),
        "{d:?}"
    );
    let nowhere = root.join("nowhere");
    let d = mesh_diagnostics(&outside, &["--package-dir", nowhere.to_str().unwrap()], &[]);
    assert!(
        d[0].contains("nowhere"),
        "the places searched are named: {d:?}"
    );

    // 1. --package-dir: the package itself or its parent.
    for dir in [root.join("ws/src/pendulum_pkg"), root.join("ws/src")] {
        let d = mesh_diagnostics(&outside, &["--package-dir", dir.to_str().unwrap()], &[]);
        assert!(d.is_empty(), "--package-dir {}: {d:?}", dir.display());
    }
    // `inspect` shows the mesh as the world reads it: where it was found, format, triangles;
    // and, when not found, why.
    let src = root.join("ws/src");
    let (_, doc) = mesh_report(&outside, &["--package-dir", src.to_str().unwrap()], &[]);
    let c = &doc["collisions"][0];
    assert_eq!(c["shape"], "mesh");
    assert_eq!(c["format"], "stl");
    assert_eq!(c["triangles"], 2);
    assert!(
        c["resolved"]
            .as_str()
            .unwrap()
            .ends_with("pendulum_pkg/meshes/cube.stl"),
        "{c}"
    );
    // The visual mesh resolves the same way, with its colour.
    let v = &doc["visuals"][0];
    assert_eq!(
        (v["shape"].as_str(), v["triangles"].as_u64()),
        (Some("mesh"), Some(2))
    );
    assert_eq!(v["resolved"], c["resolved"]);
    assert_eq!(v["rgba"], serde_json::json!([1.0, 0.0, 0.0, 1.0]));
    let (_, doc) = mesh_report(&outside, &[], &[]);
    assert!(doc["collisions"][0]["resolved"].is_null());
    assert!(doc["visuals"][0]["resolved"].is_null());
    assert!(
        doc["collisions"][0]["not_read"]
            .as_str()
            .unwrap()
            .contains("not found")
    );
    // 2. ROS_PACKAGE_PATH: a root two levels above the package, found by its package.xml.
    let d = mesh_diagnostics(&outside, &[], &[("ROS_PACKAGE_PATH", &root.join("ws"))]);
    assert!(d.is_empty(), "ROS_PACKAGE_PATH: {d:?}");
    // 3. AMENT_PREFIX_PATH and CMAKE_PREFIX_PATH: <prefix>/share/<pkg>.
    for var in ["AMENT_PREFIX_PATH", "CMAKE_PREFIX_PATH"] {
        let d = mesh_diagnostics(&outside, &[], &[(var, &root.join("install"))]);
        assert!(d.is_empty(), "{var}: {d:?}");
    }
    // 4. The URDF's ancestors: a URDF inside <prefix>/share/<pkg>/urdf finds its package.
    let inside = root.join(format!("install/share/{PKG}/urdf/pendulum.urdf"));
    std::fs::create_dir_all(inside.parent().unwrap()).unwrap();
    std::fs::write(&inside, urdf()).unwrap();
    let d = mesh_diagnostics(&inside, &[], &[]);
    assert!(d.is_empty(), "ancestors: {d:?}");
    let _ = std::fs::remove_dir_all(&root);
}

/// A scenario's `package_dirs` (relative to the scenario file) reach the URDF loader: the
/// resolved scenario's robot has no mesh diagnostic.
#[test]
fn a_scenario_names_its_package_directories() {
    let root = std::env::temp_dir().join(format!("loadshare-packages-scn-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    package(&root.join("pkgs/pendulum_pkg"));
    let scenario_dir: PathBuf = root.join("scenarios");
    std::fs::create_dir_all(&scenario_dir).unwrap();
    std::fs::write(scenario_dir.join("pendulum.urdf"), urdf()).unwrap();
    let text = |dirs: &str| {
        format!(
            "name = \"p\"\n{dirs}\n[simulation]\nduration = 0.01\n[object]\nshape = \"box\"\n\
             size = [0.1, 0.1, 0.1]\nmass = 1.0\n[[robot]]\nname = \"p\"\nurdf = \"pendulum.urdf\"\n\
             grip_frame = \"bob\"\ngrip = {{ xyz = [0.0, 0.0, 0.0] }}\n[[waypoint]]\nt = 0.0\n\
             xyz = [0.0, 0.0, 0.3]\n"
        )
    };
    let load = |dirs: &str| {
        let path = scenario_dir.join("s.toml");
        std::fs::write(&path, text(dirs)).unwrap();
        loadshare::scenario::load_file(&path).unwrap()
    };
    let mesh_diags = |spec: &loadshare::scenario::CellSpec| {
        spec.arms()[0]
            .model()
            .diagnostics
            .iter()
            .filter(|d| d.message.contains("cube.stl"))
            .count()
    };
    // (A ROS environment that holds `test_description` would find it in the first case too;
    // no such package exists outside this test.)
    assert_eq!(
        mesh_diags(&load("")),
        2,
        "without package_dirs the mesh is not found"
    );
    assert_eq!(mesh_diags(&load("package_dirs = [\"../pkgs\"]")), 0);
    let _ = std::fs::remove_dir_all(&root);
}
