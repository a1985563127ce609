//! `package://<pkg>/<path>` URIs resolved the way ROS tools and Pinocchio do, in this order:
//!
//! 1. the explicit package directories ([`PackagePaths::dirs`]: a scenario's `package_dirs`, the
//!    CLI's `--package-dir`): each is the package itself (its `package.xml` names it, or the
//!    directory is named after it) or holds it as a child;
//! 2. `ROS_PACKAGE_PATH`: colon-separated roots, searched (at most [`MAX_SEARCH_DEPTH`] levels
//!    down) for a directory that is the package (its `package.xml` names it) or is named after
//!    it;
//! 3. `AMENT_PREFIX_PATH`, then `CMAKE_PREFIX_PATH`: `<prefix>/share/<pkg>`;
//! 4. as a fallback, the URDF file's ancestors: one named `<pkg>`, or one holding
//!    `share/<pkg>` or a child `<pkg>`.
//!
//! An unresolved URI is not an error (dynamics needs no mesh): the caller turns the message,
//! which names the package and every place searched, into a load diagnostic.

use std::path::{Path, PathBuf};

/// How deep below a `ROS_PACKAGE_PATH` root a package is looked for (rospack crawls the whole
/// tree; a bound keeps a root like `/` from taking minutes).
pub const MAX_SEARCH_DEPTH: usize = 4;

/// Where `package://` URIs are looked for (module docs). Built once per load.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PackagePaths {
    /// Explicit package directories, searched first.
    pub dirs: Vec<PathBuf>,
    /// `ROS_PACKAGE_PATH` roots.
    pub ros_package_path: Vec<PathBuf>,
    /// `AMENT_PREFIX_PATH` then `CMAKE_PREFIX_PATH` prefixes.
    pub prefixes: Vec<PathBuf>,
}

fn split_paths(value: Option<String>) -> Vec<PathBuf> {
    value
        .map(|v| {
            v.split(':')
                .filter(|s| !s.is_empty())
                .map(PathBuf::from)
                .collect()
        })
        .unwrap_or_default()
}

/// The package name a `package.xml` declares (`<name>…</name>`), if it can be read.
fn declared_name(dir: &Path) -> Option<String> {
    let text = crate::read_limited(&dir.join("package.xml"), 1 << 20).ok()?;
    let start = text.find("<name>")? + "<name>".len();
    let end = start + text[start..].find("</name>")?;
    Some(text[start..end].trim().to_string())
}

/// Whether `dir` is package `pkg`: its `package.xml` names it, or (without one) its name is.
fn is_package(dir: &Path, pkg: &str) -> bool {
    if !dir.is_dir() {
        return false;
    }
    match declared_name(dir) {
        Some(name) => name == pkg,
        None => dir.file_name().is_some_and(|n| n == pkg),
    }
}

/// The shallowest directory at most `depth` levels below `root` that is package `pkg`
/// (breadth first, in name order within a level: the same answer on every machine).
fn find_below(root: &Path, pkg: &str, depth: usize) -> Option<PathBuf> {
    let mut level = vec![root.to_path_buf()];
    for d in 0..=depth {
        if let Some(p) = level.iter().find(|p| is_package(p, pkg)) {
            return Some(p.clone());
        }
        if d == depth {
            break;
        }
        let mut next = Vec::new();
        for dir in &level {
            let Ok(entries) = std::fs::read_dir(dir) else {
                continue;
            };
            let mut children: Vec<PathBuf> = entries
                .filter_map(|e| e.ok())
                .filter(|e| e.file_type().is_ok_and(|t| t.is_dir()))
                .filter(|e| !e.file_name().to_string_lossy().starts_with('.'))
                .map(|e| e.path())
                .collect();
            children.sort();
            next.extend(children);
        }
        level = next;
    }
    None
}

impl PackagePaths {
    /// `dirs` first, then the environment as the process sees it (`ROS_PACKAGE_PATH`,
    /// `AMENT_PREFIX_PATH`, `CMAKE_PREFIX_PATH`).
    pub fn from_env(dirs: Vec<PathBuf>) -> Self {
        Self::from_vars(dirs, |k| std::env::var(k).ok())
    }

    /// `dirs` first, then the environment as `var` gives it (for tests and embedding).
    pub fn from_vars(dirs: Vec<PathBuf>, var: impl Fn(&str) -> Option<String>) -> Self {
        let mut prefixes = split_paths(var("AMENT_PREFIX_PATH"));
        prefixes.extend(split_paths(var("CMAKE_PREFIX_PATH")));
        Self {
            dirs,
            ros_package_path: split_paths(var("ROS_PACKAGE_PATH")),
            prefixes,
        }
    }

    /// The directory of package `pkg` (module docs), or the places searched, for the message.
    /// `urdf_dir` is the URDF file's directory (the fallback's start), if the URDF is a file.
    pub fn find(&self, pkg: &str, urdf_dir: Option<&Path>) -> Result<PathBuf, String> {
        let mut searched = Vec::new();
        for d in &self.dirs {
            // The package itself, or one of its children.
            if let Some(p) = find_below(d, pkg, 1) {
                return Ok(p);
            }
            searched.push(format!("package dir {}", d.display()));
        }
        for root in &self.ros_package_path {
            if let Some(p) = find_below(root, pkg, MAX_SEARCH_DEPTH) {
                return Ok(p);
            }
            searched.push(format!("ROS_PACKAGE_PATH {}", root.display()));
        }
        for prefix in &self.prefixes {
            let p = prefix.join("share").join(pkg);
            if p.is_dir() {
                return Ok(p);
            }
            searched.push(format!("{}", p.display()));
        }
        if let Some(start) = urdf_dir {
            let start = std::fs::canonicalize(start).unwrap_or_else(|_| start.to_path_buf());
            for a in start.ancestors() {
                if a.file_name().is_some_and(|n| n == pkg) && a.is_dir() {
                    return Ok(a.to_path_buf());
                }
                for p in [a.join("share").join(pkg), a.join(pkg)] {
                    if p.is_dir() {
                        return Ok(p);
                    }
                }
            }
            searched.push(format!("the ancestors of {}", start.display()));
        }
        Err(if searched.is_empty() {
            "no package directory, ROS_PACKAGE_PATH, AMENT_PREFIX_PATH or CMAKE_PREFIX_PATH \
             is set, and the URDF is not a file"
                .to_string()
        } else {
            format!("searched {}", searched.join(", "))
        })
    }

    /// The file a `package://pkg/rest` URI names, or why it cannot be found (the package and
    /// the places searched).
    pub fn resolve(&self, uri: &str, urdf_dir: Option<&Path>) -> Result<PathBuf, String> {
        let rest = uri
            .strip_prefix("package://")
            .ok_or_else(|| format!("`{uri}` is not a package:// URI"))?;
        let (pkg, path) = rest.split_once('/').unwrap_or((rest, ""));
        if pkg.is_empty() || pkg == "." || pkg == ".." || pkg.contains('\\') {
            return Err(format!("`{uri}` names no package"));
        }
        let dir = self
            .find(pkg, urdf_dir)
            .map_err(|why| format!("package `{pkg}` not found ({why})"))?;
        let file = dir.join(path);
        if file.exists() {
            Ok(file)
        } else {
            Err(format!(
                "package `{pkg}` is {}, but it has no {path}",
                dir.display()
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ROS-style tree: `<root>/src/my_robot_description/{package.xml, meshes/link.stl}`.
    fn tree(tag: &str) -> PathBuf {
        let root = std::env::temp_dir().join(format!("loadshare-pkg-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let pkg = root.join("src/description_dir");
        std::fs::create_dir_all(pkg.join("meshes")).unwrap();
        std::fs::create_dir_all(pkg.join("urdf")).unwrap();
        std::fs::write(
            pkg.join("package.xml"),
            "<package format=\"3\"><name>my_robot_description</name></package>",
        )
        .unwrap();
        std::fs::write(pkg.join("meshes/link.stl"), "solid x\nendsolid x\n").unwrap();
        // An install prefix: <prefix>/share/<pkg>.
        let share = root.join("install/share/my_robot_description/meshes");
        std::fs::create_dir_all(&share).unwrap();
        std::fs::write(share.join("link.stl"), "solid y\nendsolid y\n").unwrap();
        root
    }

    const URI: &str = "package://my_robot_description/meshes/link.stl";

    #[test]
    fn every_route_resolves_in_order() {
        let root = tree("routes");
        let src = root.join("src/description_dir");
        let none = |_: &str| None;
        // 1. An explicit directory that is the package (named by package.xml, not by its name),
        //    or holds it.
        let p = PackagePaths::from_vars(vec![src.clone()], none);
        assert_eq!(p.resolve(URI, None).unwrap(), src.join("meshes/link.stl"));
        // 2. ROS_PACKAGE_PATH: found two levels down by its package.xml.
        let r = root.display().to_string();
        let p = PackagePaths::from_vars(vec![], |k| (k == "ROS_PACKAGE_PATH").then(|| r.clone()));
        assert_eq!(p.resolve(URI, None).unwrap(), src.join("meshes/link.stl"));
        // 3. AMENT_PREFIX_PATH: <prefix>/share/<pkg>.
        let prefix = format!("/nonexistent:{}", root.join("install").display());
        let p = PackagePaths::from_vars(vec![], |k| {
            (k == "AMENT_PREFIX_PATH").then(|| prefix.clone())
        });
        assert_eq!(
            p.resolve(URI, None).unwrap(),
            root.join("install/share/my_robot_description/meshes/link.stl")
        );
        // 4. The URDF's ancestors: <root>/install/share/<pkg> from a URDF in <root>/somewhere.
        let urdf_dir = root.join("install/share/other/urdf");
        std::fs::create_dir_all(&urdf_dir).unwrap();
        let p = PackagePaths::from_vars(vec![], none);
        let found = p.resolve(URI, Some(&urdf_dir)).unwrap();
        assert!(
            found.ends_with("share/my_robot_description/meshes/link.stl"),
            "{found:?}"
        );
        // The explicit directory wins over the environment.
        let p = PackagePaths::from_vars(vec![src.clone()], |k| {
            (k == "AMENT_PREFIX_PATH").then(|| prefix.clone())
        });
        assert_eq!(p.resolve(URI, None).unwrap(), src.join("meshes/link.stl"));
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn an_unresolved_uri_names_the_package_and_the_places_searched() {
        let root = tree("missing");
        let p = PackagePaths::from_vars(vec![root.join("nowhere")], |k| {
            (k == "CMAKE_PREFIX_PATH").then(|| "/opt/none".to_string())
        });
        let why = p
            .resolve("package://other_pkg/meshes/a.dae", None)
            .unwrap_err();
        assert!(why.contains("package `other_pkg` not found"), "{why}");
        assert!(
            why.contains("nowhere") && why.contains("/opt/none/share/other_pkg"),
            "{why}"
        );
        // The package found, the file not.
        let p = PackagePaths::from_vars(vec![root.join("src")], |_| None);
        let why = p
            .resolve("package://my_robot_description/meshes/gone.stl", None)
            .unwrap_err();
        assert!(why.contains("has no meshes/gone.stl"), "{why}");
        assert!(p.resolve("package:///x", None).is_err());
        std::fs::remove_dir_all(&root).unwrap();
    }
}
