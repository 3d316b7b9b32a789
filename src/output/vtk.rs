//! Particle snapshots as VTK XML unstructured grids (`.vtu`).
//!
//! Files are written by vtkio as inline base64 binary (`format="binary"`, little endian,
//! `header_type="UInt64"`, no compression, file `version="1.0"`), which ParaView and meshio read.
//! Every particle is one `VTK_VERTEX` cell, and every [`Field`] is a point-data array: `Float64`
//! for scalars, vectors (3 components) and tensors (9 components, row major), `Int32` for
//! integers. vtkio cannot write `FieldData`, so the snapshot time is spliced in afterwards as the
//! conventional `TimeValue` field-data array (ASCII, shortest round-trip form), which
//! [`read_vtu`] reads back exactly.

use std::collections::HashSet;
use std::path::Path;

use vtkio::Vtk;
use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataArray, DataSet, ElementType, IOBuffer, Piece,
    UnstructuredGridPiece, Version, VertexNumbers,
};

use super::files::{OutputError, write_atomic};

/// Name of the field-data array holding the snapshot time (the name ParaView recognises).
const TIME_VALUE: &str = "TimeValue";

/// One snapshot of the particles, in output order.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// Simulation time of the snapshot.
    pub time: f64,
    /// Particle positions.
    pub positions: Vec<[f64; 3]>,
    /// Per-particle fields, each with one value per position.
    pub fields: Vec<Field>,
}

/// A named per-particle array.
#[derive(Clone, Debug, PartialEq)]
pub struct Field {
    /// Array name as shown in ParaView; must be non-empty and unique within a snapshot.
    pub name: String,
    /// The values, one per particle.
    pub data: FieldData,
}

/// The values of a [`Field`], one entry per particle.
#[derive(Clone, Debug, PartialEq)]
pub enum FieldData {
    /// One `f64` per particle (`Float64`, 1 component).
    Scalar(Vec<f64>),
    /// A 3-vector per particle (`Float64`, 3 components).
    Vector(Vec<[f64; 3]>),
    /// A 3x3 tensor per particle in row-major order (`Float64`, 9 components).
    Tensor(Vec<[f64; 9]>),
    /// One `i32` per particle (`Int32`, 1 component).
    Int(Vec<i32>),
}

impl FieldData {
    /// Number of particles (tuples) in the array.
    pub fn len(&self) -> usize {
        match self {
            FieldData::Scalar(v) => v.len(),
            FieldData::Vector(v) => v.len(),
            FieldData::Tensor(v) => v.len(),
            FieldData::Int(v) => v.len(),
        }
    }

    /// Whether the array holds no particles.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Writes `snap` to `path` as a binary VTK XML unstructured grid, atomically (see
/// [`write_atomic`]).
///
/// Fails with [`OutputError::Invalid`] if a field's length differs from the number of positions,
/// or if field names are empty or repeated. A non-finite `time` is not stored (so [`read_vtu`]
/// returns NaN for it).
pub fn write_vtu(path: &Path, snap: &Snapshot) -> Result<(), OutputError> {
    let bytes = encode_vtu(path, snap)?;
    write_atomic(path, &bytes)
}

/// Reads a `.vtu` file with a single piece, such as those written by [`write_vtu`].
///
/// Point arrays map back to [`FieldData`] by type and component count: 1-component `Int32` gives
/// [`FieldData::Int`]; any other numeric type is converted to `f64` and gives a scalar, vector or
/// tensor for 1, 3 or 9 components. Other component counts are an error. The time is taken from
/// an ASCII `TimeValue` field-data array, and is NaN if there is none. Note that vtkio silently
/// skips point arrays it cannot decode.
pub fn read_vtu(path: &Path) -> Result<Snapshot, OutputError> {
    let bytes = std::fs::read(path).map_err(|e| OutputError::io("read", path, e))?;
    let time = parse_time_value(&bytes).unwrap_or(f64::NAN);
    let vtk = Vtk::parse_xml(&bytes[..]).map_err(|e| vtk_error(path, e))?;

    let mut pieces = match vtk.data {
        DataSet::UnstructuredGrid { pieces, .. } => pieces,
        _ => return Err(OutputError::invalid(path, "not an UnstructuredGrid file")),
    };
    if pieces.len() != 1 {
        return Err(OutputError::invalid(path, format!("expected exactly one piece, found {}", pieces.len())));
    }
    let piece = match pieces.pop() {
        Some(Piece::Inline(piece)) => *piece,
        _ => {
            return Err(OutputError::invalid(path, "piece data is not stored inline"));
        }
    };

    let coords = piece
        .points
        .cast_into::<f64>()
        .ok_or_else(|| OutputError::invalid(path, "point coordinates are not numeric"))?;
    if coords.len() % 3 != 0 {
        return Err(OutputError::invalid(path, format!("{} point coordinates is not a multiple of 3", coords.len())));
    }
    let positions = chunks::<3>(&coords);

    let mut fields = Vec::new();
    for attribute in piece.data.point {
        let Attribute::DataArray(DataArray { name, elem, data }) = attribute else {
            continue; // Legacy-only field attributes never occur in XML files.
        };
        let data = decode_field(path, &name, elem.num_comp(), data)?;
        if data.len() != positions.len() {
            return Err(OutputError::invalid(
                path,
                format!("point array {name:?} has {} tuples for {} points", data.len(), positions.len()),
            ));
        }
        fields.push(Field { name, data });
    }

    Ok(Snapshot { time, positions, fields })
}

/// Builds the complete `.vtu` document for `snap`; `path` is only used in error messages.
fn encode_vtu(path: &Path, snap: &Snapshot) -> Result<Vec<u8>, OutputError> {
    let n = snap.positions.len();
    let mut names = HashSet::new();
    for field in &snap.fields {
        if field.name.is_empty() {
            return Err(OutputError::invalid(path, "a field has an empty name"));
        }
        if !names.insert(field.name.as_str()) {
            return Err(OutputError::invalid(path, format!("field name {:?} is used twice", field.name)));
        }
        if field.data.len() != n {
            return Err(OutputError::invalid(
                path,
                format!("field {:?} has {} values for {n} positions", field.name, field.data.len()),
            ));
        }
    }

    let points: Vec<f64> = snap.positions.iter().flatten().copied().collect();
    let cells = Cells {
        cell_verts: VertexNumbers::XML { connectivity: (0..n as u64).collect(), offsets: (1..=n as u64).collect() },
        types: vec![CellType::Vertex; n],
    };
    let point = snap.fields.iter().map(encode_field).collect();

    let vtk = Vtk {
        version: Version::new((1, 0)),
        title: String::new(),
        byte_order: ByteOrder::LittleEndian,
        file_path: None,
        data: DataSet::inline(UnstructuredGridPiece {
            points: IOBuffer::F64(points),
            cells,
            data: Attributes { point, cell: Vec::new() },
        }),
    };
    let mut xml = Vec::new();
    vtk.write_xml(&mut xml).map_err(|e| vtk_error(path, e))?;

    if snap.time.is_finite() {
        insert_time_value(&mut xml, snap.time).ok_or_else(|| OutputError::Vtk {
            path: path.to_path_buf(),
            message: "vtkio output has no <UnstructuredGrid> element".into(),
        })?;
    }
    Ok(xml)
}

fn encode_field(field: &Field) -> Attribute {
    let scalars = ElementType::Scalars { num_comp: 1, lookup_table: None };
    let (elem, data) = match &field.data {
        FieldData::Scalar(v) => (scalars, IOBuffer::F64(v.clone())),
        FieldData::Vector(v) => (ElementType::Vectors, IOBuffer::F64(v.iter().flatten().copied().collect())),
        FieldData::Tensor(v) => (ElementType::Tensors, IOBuffer::F64(v.iter().flatten().copied().collect())),
        FieldData::Int(v) => (scalars, IOBuffer::I32(v.clone())),
    };
    Attribute::DataArray(DataArray { name: field.name.clone(), elem, data })
}

fn decode_field(path: &Path, name: &str, num_comp: u32, data: IOBuffer) -> Result<FieldData, OutputError> {
    if let (1, IOBuffer::I32(v)) = (num_comp, &data) {
        return Ok(FieldData::Int(v.clone()));
    }
    let values = data
        .cast_into::<f64>()
        .ok_or_else(|| OutputError::invalid(path, format!("point array {name:?} is not numeric")))?;
    if values.len() % num_comp.max(1) as usize != 0 {
        return Err(OutputError::invalid(path, format!("point array {name:?} is not a whole number of tuples")));
    }
    match num_comp {
        1 => Ok(FieldData::Scalar(values)),
        3 => Ok(FieldData::Vector(chunks::<3>(&values))),
        9 => Ok(FieldData::Tensor(chunks::<9>(&values))),
        _ => Err(OutputError::invalid(
            path,
            format!("point array {name:?} has {num_comp} components; expected 1, 3 or 9"),
        )),
    }
}

/// Splits a flat slice (whose length is a multiple of `N`) into `N`-arrays.
fn chunks<const N: usize>(flat: &[f64]) -> Vec<[f64; N]> {
    flat.chunks_exact(N)
        .map(|c| {
            let mut a = [0.0; N];
            a.copy_from_slice(c);
            a
        })
        .collect()
}

fn vtk_error(path: &Path, e: vtkio::Error) -> OutputError {
    OutputError::Vtk { path: path.to_path_buf(), message: e.to_string() }
}

/// Inserts a `TimeValue` field-data element right after the `<UnstructuredGrid>` start tag.
/// Returns `None` if that tag is missing.
fn insert_time_value(xml: &mut Vec<u8>, time: f64) -> Option<()> {
    const GRID: &[u8] = b"<UnstructuredGrid>";
    let at = find(xml, GRID)? + GRID.len();
    // `{:e}` prints the shortest form that parses back to the same f64.
    let field_data = format!(
        "<FieldData><DataArray type=\"Float64\" Name=\"{TIME_VALUE}\" NumberOfTuples=\"1\" \
         format=\"ascii\">{time:e}</DataArray></FieldData>"
    );
    xml.splice(at..at, field_data.into_bytes());
    Some(())
}

/// Finds the ASCII `TimeValue` array inside the `FieldData` element and parses its first value.
fn parse_time_value(xml: &[u8]) -> Option<f64> {
    let start = find(xml, b"<FieldData")?;
    let len = find(&xml[start..], b"</FieldData>")?;
    let section = std::str::from_utf8(&xml[start..start + len]).ok()?;
    let mut rest = section;
    while let Some(pos) = rest.find("<DataArray") {
        rest = &rest[pos..];
        let tag_end = rest.find('>')?;
        let tag = &rest[..tag_end];
        let body = &rest[tag_end + 1..];
        let has_name = tag.contains(&format!("Name=\"{TIME_VALUE}\""));
        if has_name && tag.contains("format=\"ascii\"") {
            let text = &body[..body.find("</DataArray>")?];
            return text.split_whitespace().next()?.parse().ok();
        }
        rest = body;
    }
    None
}

fn find(haystack: &[u8], needle: &[u8]) -> Option<usize> {
    haystack.windows(needle.len()).position(|w| w == needle)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A snapshot with every field kind and awkward but finite values.
    fn awkward_snapshot() -> Snapshot {
        Snapshot {
            time: 0.1 + 0.2,
            positions: vec![
                [0.0, -0.0, 1.0],
                [-1.5e300, 1e-300, 5e-324],
                [f64::MAX, f64::MIN_POSITIVE, -std::f64::consts::PI],
            ],
            fields: vec![
                Field { name: "density".into(), data: FieldData::Scalar(vec![1000.0, -1e-300, 1e300]) },
                Field {
                    name: "velocity".into(),
                    data: FieldData::Vector(vec![
                        [1.0, 2.0, 3.0],
                        [-1e300, 1e-300, -0.0],
                        [f64::EPSILON, -f64::MAX, 1.0 / 3.0],
                    ]),
                },
                Field {
                    name: "stress".into(),
                    data: FieldData::Tensor(vec![
                        [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0],
                        [-1e300, 1e-300, 1e300, -1e-300, 0.0, -0.0, 2.5, -2.5, 1e-10],
                        [f64::MIN, f64::MAX, 5e-324, -5e-324, 0.1, 0.2, 0.3, 0.4, 0.5],
                    ]),
                },
                Field { name: "material".into(), data: FieldData::Int(vec![i32::MIN, -1, i32::MAX]) },
                Field { name: "second scalar & <odd> \"name\"".into(), data: FieldData::Scalar(vec![-1.0, 0.0, 1.0]) },
            ],
        }
    }

    /// Bitwise comparison, so that -0.0 vs 0.0 and the last ulp both count.
    fn assert_bitwise_eq(a: &Snapshot, b: &Snapshot) {
        fn bits(v: impl IntoIterator<Item = f64>) -> Vec<u64> {
            v.into_iter().map(f64::to_bits).collect()
        }
        assert_eq!(a, b);
        assert_eq!(a.time.to_bits(), b.time.to_bits());
        assert_eq!(bits(a.positions.iter().flatten().copied()), bits(b.positions.iter().flatten().copied()));
        for (fa, fb) in a.fields.iter().zip(&b.fields) {
            let flat = |d: &FieldData| -> Vec<u64> {
                match d {
                    FieldData::Scalar(v) => bits(v.iter().copied()),
                    FieldData::Vector(v) => bits(v.iter().flatten().copied()),
                    FieldData::Tensor(v) => bits(v.iter().flatten().copied()),
                    FieldData::Int(v) => v.iter().map(|&i| i as u64).collect(),
                }
            };
            assert_eq!(flat(&fa.data), flat(&fb.data), "field {}", fa.name);
        }
    }

    #[test]
    fn round_trip_is_exact() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("snap.vtu");
        let snap = awkward_snapshot();
        write_vtu(&path, &snap).unwrap();
        let back = read_vtu(&path).unwrap();
        assert_bitwise_eq(&snap, &back);
    }

    #[test]
    fn file_is_binary_xml_with_vertex_cells_and_time_value() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("snap.vtu");
        write_vtu(&path, &awkward_snapshot()).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("<VTKFile type=\"UnstructuredGrid\" version=\"1.0\""));
        assert!(text.contains("byte_order=\"LittleEndian\""));
        assert!(text.contains("NumberOfPoints=\"3\" NumberOfCells=\"3\""));
        assert!(text.contains("format=\"binary\""));
        assert!(text.contains("Name=\"TimeValue\""));
        assert!(text.contains("type=\"Int32\" Name=\"material\""));
        assert!(text.contains("Name=\"stress\" format=\"binary\" NumberOfComponents=\"9\""));
        assert_eq!(text.matches("format=\"ascii\"").count(), 1, "only the time is ASCII");
    }

    #[test]
    fn round_trip_of_empty_snapshot() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("empty.vtu");
        let snap = Snapshot {
            time: 0.0,
            positions: Vec::new(),
            fields: vec![Field { name: "p".into(), data: FieldData::Scalar(Vec::new()) }],
        };
        write_vtu(&path, &snap).unwrap();
        assert_eq!(read_vtu(&path).unwrap(), snap);
    }

    #[test]
    fn non_finite_time_is_not_stored() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("nan.vtu");
        let snap = Snapshot { time: f64::INFINITY, positions: vec![[1.0, 2.0, 3.0]], fields: Vec::new() };
        write_vtu(&path, &snap).unwrap();
        let back = read_vtu(&path).unwrap();
        assert!(back.time.is_nan());
        assert_eq!(back.positions, snap.positions);
    }

    #[test]
    fn rejects_inconsistent_snapshots() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.vtu");
        let field = |name: &str, n: usize| Field { name: name.into(), data: FieldData::Int(vec![0; n]) };
        for fields in [vec![field("short", 1)], vec![field("", 2)], vec![field("twice", 2), field("twice", 2)]] {
            let snap = Snapshot { time: 1.0, positions: vec![[0.0; 3]; 2], fields };
            let err = write_vtu(&path, &snap).unwrap_err();
            assert!(matches!(err, OutputError::Invalid { .. }), "{err}");
            assert!(err.to_string().contains("bad.vtu"), "{err}");
        }
        assert!(!path.exists());
    }

    #[test]
    fn read_errors_name_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("missing.vtu");
        let err = read_vtu(&missing).unwrap_err();
        assert!(matches!(err, OutputError::Io { .. }));
        assert!(err.to_string().contains("missing.vtu"), "{err}");

        let garbage = dir.path().join("garbage.vtu");
        std::fs::write(&garbage, b"not xml at all").unwrap();
        let err = read_vtu(&garbage).unwrap_err();
        assert!(err.to_string().contains("garbage.vtu"), "{err}");
    }

    /// Writes `reference.vtu` and `reference.json` for `tests/vtk_independent_reader.py`, into
    /// `$TANAH_VTK_REFERENCE_DIR` if set (else a temporary directory).
    #[test]
    fn writes_reference_files_for_independent_reader() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = match std::env::var_os("TANAH_VTK_REFERENCE_DIR") {
            Some(dir) => {
                let dir = std::path::PathBuf::from(dir);
                std::fs::create_dir_all(&dir).unwrap();
                dir
            }
            None => tmp.path().to_path_buf(),
        };
        let snap = awkward_snapshot();
        let vtu = dir.join("reference.vtu");
        let json = dir.join("reference.json");
        write_vtu(&vtu, &snap).unwrap();

        let fields: serde_json::Map<String, serde_json::Value> = snap
            .fields
            .iter()
            .map(|f| {
                let values = match &f.data {
                    FieldData::Scalar(v) => serde_json::json!(v),
                    FieldData::Vector(v) => serde_json::json!(v),
                    FieldData::Tensor(v) => serde_json::json!(v),
                    FieldData::Int(v) => serde_json::json!(v),
                };
                (f.name.clone(), values)
            })
            .collect();
        let doc = serde_json::json!({
            "time": snap.time,
            "points": snap.positions,
            "fields": fields,
        });
        let text = serde_json::to_string_pretty(&doc).unwrap();
        write_atomic(&json, text.as_bytes()).unwrap();

        assert!(vtu.is_file() && json.is_file());
        assert_bitwise_eq(&read_vtu(&vtu).unwrap(), &snap);
    }
}
