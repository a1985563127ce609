//! Mesh geometry read with `mesh-loader` (the pure-Rust parser behind `urdf-viz`): STL
//! (binary or ASCII), COLLADA (`.dae`) and Wavefront OBJ, chosen by the file's extension, with
//! `<mesh scale>` applied. It holds up against hostile files: the size is bounded before any
//! byte is parsed ([`MAX_MESH_BYTES`], read by `loadshare_dynamics::read_limited_bytes`), the
//! triangle count after ([`MAX_MESH_TRIANGLES`]), a vertex must be finite, and a parser that
//! panics on a malformed file is caught: every failure is a message naming what is wrong, which
//! the caller turns into a diagnostic naming the file.

use std::path::Path;

use nalgebra::Vector3;

/// Largest mesh file read (bytes): a collision or visual mesh is at most a few MB.
pub const MAX_MESH_BYTES: u64 = 64 << 20;
/// Most triangles in one mesh file (a detailed CAD export has a few hundred thousand).
pub const MAX_MESH_TRIANGLES: usize = 2_000_000;

/// A mesh file's format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    /// STL, binary or ASCII.
    Stl,
    /// COLLADA (`.dae`).
    Collada,
    /// Wavefront OBJ.
    Obj,
}

impl MeshFormat {
    /// The format of `path` by its extension, or why it is not read.
    pub fn of(path: &Path) -> Result<Self, String> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .unwrap_or_default();
        match ext.as_str() {
            "stl" => Ok(Self::Stl),
            "dae" => Ok(Self::Collada),
            "obj" => Ok(Self::Obj),
            other => Err(format!(
                "format `.{other}` is not read (STL, COLLADA .dae and OBJ are)"
            )),
        }
    }

    /// `stl`, `dae`, `obj`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Stl => "stl",
            Self::Collada => "dae",
            Self::Obj => "obj",
        }
    }
}

/// A mesh read from disk: its vertices in the file's frame scaled per axis by `<mesh scale>`
/// (m), and its triangles as vertex-index triples (every sub-mesh of the file, merged).
#[derive(Clone, Debug, PartialEq)]
pub struct MeshData {
    /// The file's format.
    pub format: MeshFormat,
    /// Vertices (m, after the scale).
    pub vertices: Vec<Vector3<f64>>,
    /// Triangles (indices into `vertices`).
    pub triangles: Vec<[u32; 3]>,
}

/// Deepest XML nesting read (COLLADA files nest a dozen levels; the parser recurses, so a
/// hostile file nested 20,000 deep would overflow the stack).
pub const MAX_XML_DEPTH: usize = 256;

/// Whether the XML `bytes` nest at most `max` elements deep (a conservative scan: comments,
/// processing instructions, declarations and CDATA are skipped, self-closing tags do not nest).
/// `Err(max)` when deeper.
fn xml_depth_within(bytes: &[u8], max: usize) -> Result<(), usize> {
    let (mut depth, mut i) = (0usize, 0usize);
    let find = |from: usize, pat: &[u8]| {
        bytes[from..]
            .windows(pat.len())
            .position(|w| w == pat)
            .map(|p| from + p + pat.len())
    };
    while i < bytes.len() {
        if bytes[i] != b'<' {
            i += 1;
            continue;
        }
        let rest = &bytes[i..];
        let end = if rest.starts_with(b"<!--") {
            find(i, b"-->")
        } else if rest.starts_with(b"<![CDATA[") {
            find(i, b"]]>")
        } else if rest.starts_with(b"<?") || rest.starts_with(b"<!") {
            find(i, b">")
        } else {
            let close = find(i, b">");
            if rest.starts_with(b"</") {
                depth = depth.saturating_sub(1);
            } else if close.is_some_and(|c| bytes[c - 2] != b'/') {
                depth += 1;
                if depth > max {
                    return Err(max);
                }
            }
            close
        };
        match end {
            Some(e) => i = e,
            None => break,
        }
    }
    Ok(())
}

thread_local! {
    /// Set while this thread runs a mesh parser, whose panics are caught and reported as a
    /// malformed file: the panic hook stays quiet for them.
    static IN_PARSER: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// `f` with its panic caught, and not printed by the panic hook (installed once, it defers to
/// the previous hook for every other panic).
pub(crate) fn quiet_catch_unwind<T>(f: impl FnOnce() -> T) -> std::thread::Result<T> {
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !IN_PARSER.with(|p| p.get()) {
                previous(info);
            }
        }));
    });
    IN_PARSER.with(|p| p.set(true));
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    IN_PARSER.with(|p| p.set(false));
    r
}

/// The convex hull of the mesh at `path` (what the world simulates by default, and what the
/// replay draws): its vertices (m, scaled) and outward-wound triangles, or why not.
pub fn mesh_hull(path: &Path, scale: &Vector3<f64>) -> Result<MeshData, String> {
    let m = read_mesh(path, scale)?;
    let points: Vec<_> = m.vertices.iter().map(crate::convert::to_glam).collect();
    let (v, f) = quiet_catch_unwind(|| parry3d_f64::transformation::try_convex_hull(&points))
        .map_err(|_| "no convex hull (the hull computation failed)".to_string())?
        .map_err(|e| format!("no convex hull ({e})"))?;
    Ok(MeshData {
        format: m.format,
        vertices: v.into_iter().map(crate::convert::from_glam).collect(),
        triangles: f,
    })
}

/// Reads the mesh at `path` (module docs), or why not.
pub fn read_mesh(path: &Path, scale: &Vector3<f64>) -> Result<MeshData, String> {
    let format = MeshFormat::of(path)?;
    let bytes =
        loadshare_dynamics::read_limited_bytes(path, MAX_MESH_BYTES).map_err(|e| e.to_string())?;
    if format == MeshFormat::Collada {
        xml_depth_within(&bytes, MAX_XML_DEPTH)
            .map_err(|d| format!("malformed dae: elements nest deeper than {d} levels"))?;
    }
    let parsed = quiet_catch_unwind(|| match format {
        MeshFormat::Stl => mesh_loader::stl::from_slice(&bytes),
        MeshFormat::Collada => mesh_loader::collada::from_slice(&bytes),
        // Materials (`.mtl`) are not needed for geometry: not read.
        MeshFormat::Obj => mesh_loader::obj::from_slice(&bytes, Some(path), |_| {
            Err::<Vec<u8>, _>(std::io::Error::other("materials are not read"))
        }),
    });
    let scene = match parsed {
        Ok(Ok(scene)) => scene,
        Ok(Err(e)) => return Err(format!("malformed {}: {e}", format.name())),
        Err(_) => return Err(format!("malformed {}: the parser failed", format.name())),
    };
    let triangles: usize = scene.meshes.iter().map(|m| m.faces.len()).sum();
    if triangles > MAX_MESH_TRIANGLES {
        return Err(format!(
            "{triangles} triangles, more than the limit of {MAX_MESH_TRIANGLES}"
        ));
    }
    let mut vertices = Vec::new();
    let mut faces = Vec::with_capacity(triangles);
    for m in &scene.meshes {
        let offset = vertices.len() as u32;
        for f in &m.faces {
            if f.iter().any(|&i| i as usize >= m.vertices.len()) {
                return Err(format!(
                    "malformed {}: a face indexes no vertex",
                    format.name()
                ));
            }
            faces.push([f[0] + offset, f[1] + offset, f[2] + offset]);
        }
        vertices.extend(
            m.vertices
                .iter()
                .map(|v| Vector3::new(v[0] as f64, v[1] as f64, v[2] as f64).component_mul(scale)),
        );
    }
    if let Some(p) = vertices.iter().find(|p| !p.iter().all(|x| x.is_finite())) {
        return Err(format!(
            "a vertex is not finite: ({}, {}, {})",
            p.x, p.y, p.z
        ));
    }
    if vertices.len() < 4 {
        return Err(format!("{} vertices: not a solid", vertices.len()));
    }
    Ok(MeshData {
        format,
        vertices,
        triangles: faces,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube_triangles() -> Vec<[[f32; 3]; 3]> {
        // Two triangles per face of the unit cube [0, 1]³ (orientation does not matter here).
        let c = |i: u8| [(i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32];
        let faces = [
            [0, 1, 3, 2],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 3, 7, 6],
            [0, 2, 6, 4],
            [1, 3, 7, 5],
        ];
        faces
            .iter()
            .flat_map(|f| [[c(f[0]), c(f[1]), c(f[2])], [c(f[0]), c(f[2]), c(f[3])]])
            .collect()
    }

    #[test]
    fn binary_and_ascii_stl_give_the_same_vertices() {
        let tris = cube_triangles();
        let mut bin = vec![0u8; 80];
        bin.extend_from_slice(&(tris.len() as u32).to_le_bytes());
        let mut ascii = String::from("solid cube\n");
        for t in &tris {
            bin.extend_from_slice(&[0u8; 12]);
            ascii.push_str("facet normal 0 0 0\nouter loop\n");
            for v in t {
                for x in v {
                    bin.extend_from_slice(&x.to_le_bytes());
                }
                ascii.push_str(&format!("vertex {} {} {}\n", v[0], v[1], v[2]));
            }
            bin.extend_from_slice(&[0u8; 2]);
            ascii.push_str("endloop\nendfacet\n");
        }
        ascii.push_str("endsolid cube\n");
        let dir = std::env::temp_dir().join(format!("loadshare-stl-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (pb, pa) = (dir.join("cube_bin.stl"), dir.join("cube_ascii.stl"));
        std::fs::write(&pb, &bin).unwrap();
        std::fs::write(&pa, &ascii).unwrap();
        let scale = Vector3::new(2.0, 1.0, 0.5);
        let mb = read_mesh(&pb, &scale).unwrap();
        let ma = read_mesh(&pa, &scale).unwrap();
        assert_eq!(mb.triangles.len(), 12);
        assert_eq!(ma.triangles.len(), 12);
        let (vb, va) = (mb.vertices, ma.vertices);
        assert_eq!(vb, va);
        let max = vb
            .iter()
            .fold(Vector3::zeros(), |m: Vector3<f64>, v| m.sup(v));
        assert_eq!(max, scale, "the unit cube scaled per axis");
        std::fs::write(dir.join("junk.stl"), b"not a mesh").unwrap();
        assert!(read_mesh(&dir.join("junk.stl"), &scale).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A tetrahedron (4 vertices, 4 triangles) in COLLADA.
    const TETRA_DAE: &str = r##"<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <library_geometries>
    <geometry id="t" name="t"><mesh>
      <source id="t-pos"><float_array id="t-pos-a" count="12">0 0 0 1 0 0 0 1 0 0 0 1</float_array>
        <technique_common><accessor source="#t-pos-a" count="4" stride="3">
          <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common></source>
      <vertices id="t-v"><input semantic="POSITION" source="#t-pos"/></vertices>
      <triangles count="4"><input semantic="VERTEX" source="#t-v" offset="0"/>
        <p>0 2 1 0 1 3 0 3 2 1 2 3</p></triangles>
    </mesh></geometry>
  </library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n">
    <instance_geometry url="#t"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
"##;

    /// The same tetrahedron in OBJ.
    const TETRA_OBJ: &str =
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

    #[test]
    fn collada_and_obj_read_like_stl_and_hostile_files_are_messages() {
        let dir = std::env::temp_dir().join(format!("loadshare-mesh-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let scale = Vector3::new(2.0, 3.0, 4.0);
        for (file, text, format) in [
            ("t.dae", TETRA_DAE, MeshFormat::Collada),
            ("t.OBJ", TETRA_OBJ, MeshFormat::Obj),
        ] {
            let p = dir.join(file);
            std::fs::write(&p, text).unwrap();
            let m = read_mesh(&p, &scale).unwrap_or_else(|e| panic!("{file}: {e}"));
            assert_eq!(m.format, format);
            assert_eq!(m.triangles.len(), 4, "{file}");
            let max = m
                .vertices
                .iter()
                .fold(Vector3::zeros(), |a: Vector3<f64>, v| a.sup(v));
            assert_eq!(max, scale, "{file}: the scale applies per axis");
        }
        // Hostile files: each a message, never a panic.
        let cases: [(&str, Vec<u8>, &str); 8] = [
            (
                "truncated.dae",
                TETRA_DAE.as_bytes()[..400].to_vec(),
                "malformed dae",
            ),
            (
                "bad_index.obj",
                b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n".to_vec(),
                "malformed obj",
            ),
            (
                "nan.obj",
                b"v nan 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\n".to_vec(),
                "",
            ),
            // A binary STL header that promises 1e9 triangles in 84 bytes.
            (
                "lying.stl",
                {
                    let mut b = vec![0u8; 80];
                    b.extend_from_slice(&1_000_000_000u32.to_le_bytes());
                    b
                },
                "",
            ),
            ("empty.stl", Vec::new(), ""),
            // Found by the mutation test: deep nesting (a stack overflow in the parser) and a
            // face index past the vertices (a panic in the parser).
            (
                "nested.dae",
                format!("{}{}", "<a>".repeat(20_000), "</a>".repeat(20_000)).into_bytes(),
                "nest deeper",
            ),
            (
                "bad_index.dae",
                TETRA_DAE
                    .replace("0 2 1 0 1 3", "0 2 999999 0 1 3")
                    .into_bytes(),
                "malformed dae",
            ),
            ("mesh.ply", b"ply".to_vec(), "not read"),
        ];
        for (file, bytes, needle) in cases {
            let p = dir.join(file);
            std::fs::write(&p, &bytes).unwrap();
            let why = read_mesh(&p, &scale).expect_err(file);
            assert!(why.contains(needle), "{file}: {why}");
        }
        // Past the size limit: refused before it is parsed.
        let big = dir.join("big.stl");
        let f = std::fs::File::create(&big).unwrap();
        f.set_len(MAX_MESH_BYTES + 1).unwrap();
        let why = read_mesh(&big, &scale).unwrap_err();
        assert!(why.contains("larger than the limit"), "{why}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// `mesh` with at most `max_triangles` triangles, for drawing: the mesh itself when it has no
/// more, else a vertex clustering (each vertex moved to the mean of the vertices in its cell of
/// a uniform grid over the bounding box, triangles that collapse or repeat dropped), on the
/// finest grid, from 128 cells along the longest side down to 2, that fits; the convex hull
/// when none does. The shape stays recognisable (concavities and holes larger than a cell
/// remain), which a hull alone would not keep. Triangles keep their winding (outward for a
/// well-formed file).
pub fn simplified(mesh: &MeshData, max_triangles: usize) -> Result<MeshData, String> {
    if mesh.triangles.len() <= max_triangles {
        return Ok(mesh.clone());
    }
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for v in &mesh.vertices {
        lo = lo.inf(v);
        hi = hi.sup(v);
    }
    let extent = (hi - lo).max();
    if extent > 0.0 {
        for cells in [
            128.0, 96.0, 64.0, 48.0, 32.0, 24.0, 16.0, 12.0, 8.0, 6.0, 4.0, 3.0, 2.0,
        ] {
            let size = extent / cells;
            let mut cell_of: std::collections::HashMap<[i64; 3], u32> = Default::default();
            let mut sums: Vec<(Vector3<f64>, f64)> = Vec::new();
            let remap: Vec<u32> = mesh
                .vertices
                .iter()
                .map(|v| {
                    let c = (v - lo) / size;
                    let key = [c.x as i64, c.y as i64, c.z as i64];
                    let next = sums.len() as u32;
                    let id = *cell_of.entry(key).or_insert(next);
                    if id == next {
                        sums.push((Vector3::zeros(), 0.0));
                    }
                    let s = &mut sums[id as usize];
                    s.0 += v;
                    s.1 += 1.0;
                    id
                })
                .collect();
            let mut seen = std::collections::HashSet::new();
            let triangles: Vec<[u32; 3]> = mesh
                .triangles
                .iter()
                .map(|t| t.map(|i| remap[i as usize]))
                .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
                .filter(|t| {
                    let mut key = *t;
                    key.sort_unstable();
                    seen.insert(key)
                })
                .collect();
            if triangles.len() <= max_triangles && !triangles.is_empty() {
                return Ok(MeshData {
                    format: mesh.format,
                    vertices: sums.into_iter().map(|(s, n)| s / n).collect(),
                    triangles,
                });
            }
        }
    }
    let points: Vec<_> = mesh.vertices.iter().map(crate::convert::to_glam).collect();
    let (v, f) = quiet_catch_unwind(|| parry3d_f64::transformation::try_convex_hull(&points))
        .map_err(|_| "no convex hull (the hull computation failed)".to_string())?
        .map_err(|e| format!("no convex hull ({e})"))?;
    if f.len() > max_triangles {
        return Err(format!(
            "its convex hull has {} triangles, more than {max_triangles}",
            f.len()
        ));
    }
    Ok(MeshData {
        format: mesh.format,
        vertices: v.into_iter().map(crate::convert::from_glam).collect(),
        triangles: f,
    })
}

#[cfg(test)]
mod simplify_tests {
    use super::*;

    /// A UV sphere of radius 1 with `n` × 2n quads (4n² triangles), outward winding.
    fn sphere(n: usize) -> MeshData {
        let mut vertices = Vec::new();
        for i in 0..=n {
            let th = std::f64::consts::PI * i as f64 / n as f64;
            for j in 0..2 * n {
                let ph = std::f64::consts::PI * j as f64 / n as f64;
                vertices.push(Vector3::new(
                    th.sin() * ph.cos(),
                    th.sin() * ph.sin(),
                    th.cos(),
                ));
            }
        }
        let at = |i: usize, j: usize| (i * 2 * n + j % (2 * n)) as u32;
        let mut triangles = Vec::new();
        for i in 0..n {
            for j in 0..2 * n {
                triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
        MeshData {
            format: MeshFormat::Stl,
            vertices,
            triangles,
        }
    }

    #[test]
    fn a_mesh_past_the_budget_is_clustered_within_it_and_keeps_its_shape() {
        let fine = sphere(100);
        assert_eq!(fine.triangles.len(), 40_000);
        let small = simplified(&fine, 2000).unwrap();
        assert!(small.triangles.len() <= 2000, "{}", small.triangles.len());
        // Not collapsed to a handful: the finest grid that fits keeps most of the budget.
        assert!(small.triangles.len() >= 500, "{}", small.triangles.len());
        // Every vertex stays near the sphere (a cluster mean is inside its cell, whose size is
        // 2/16 here at most, so within a cell diagonal of the surface).
        for v in &small.vertices {
            assert!((v.norm() - 1.0).abs() < 0.25, "{v:?}");
        }
        // Outward winding kept: the triangles' normals point away from the centre.
        let outward = small
            .triangles
            .iter()
            .filter(|t| {
                let [a, b, c] = t.map(|i| small.vertices[i as usize]);
                (b - a).cross(&(c - a)).dot(&(a + b + c)) > 0.0
            })
            .count();
        assert!(outward * 10 >= small.triangles.len() * 9, "{outward}");
        // Within the budget already: unchanged.
        let coarse = sphere(10);
        assert_eq!(simplified(&coarse, 2000).unwrap(), coarse);
    }
}
