//! ParaView particle snapshots: one VTK XML unstructured grid (.vtu) per frame, with every
//! particle a vertex cell, and a .pvd collection that plays them as an animation.

use crate::engine::frame::{Frame, FrameSink};
use crate::protocols::SnapshotFactory;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Writes `<stem>_<k>.vtu` for each frame into a folder and keeps `<stem>.pvd` current, so an
/// interrupted run leaves a collection that opens.
#[derive(Debug)]
pub struct VtkWriter {
    folder: PathBuf,
    stem: String,
    written: Vec<(f64, String)>,
}

impl VtkWriter {
    /// A writer into `folder` (created) for files named after `stem`.
    pub fn new(folder: &Path, stem: &str) -> std::io::Result<Self> {
        std::fs::create_dir_all(folder)?;
        Ok(Self {
            folder: folder.to_path_buf(),
            stem: stem.to_string(),
            written: Vec::new(),
        })
    }

    fn pvd(&self) -> String {
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n",
        );
        for (t, f) in &self.written {
            let _ = writeln!(s, "<DataSet timestep=\"{t:.9e}\" part=\"0\" file=\"{f}\"/>");
        }
        s.push_str("</Collection>\n</VTKFile>\n");
        s
    }
}

impl FrameSink for VtkWriter {
    fn write(&mut self, frame: &Frame) -> Result<(), String> {
        let name = format!("{}_{:06}.vtu", self.stem, self.written.len());
        super::write_file(&self.folder.join(&name), vtu(frame).as_bytes())
            .map_err(|e| format!("{e:#}"))?;
        self.written.push((frame.t, name));
        super::write_file(
            &self.folder.join(format!("{}.pvd", self.stem)),
            self.pvd().as_bytes(),
        )
        .map_err(|e| format!("{e:#}"))
    }
}

/// Snapshot writers under `<folder>/`, a frame every `every` steps.
pub struct VtkSnapshots {
    /// The snapshot folder.
    pub folder: PathBuf,
    /// Steps between frames (≥ 1).
    pub every: usize,
}

impl SnapshotFactory for VtkSnapshots {
    fn every(&self) -> usize {
        self.every
    }

    fn open(&self, stem: &str) -> Result<Box<dyn FrameSink>, String> {
        VtkWriter::new(&self.folder, stem)
            .map(|w| Box::new(w) as Box<dyn FrameSink>)
            .map_err(|e| format!("{}: {e}", self.folder.display()))
    }
}

fn data_array(
    s: &mut String,
    kind: &str,
    name: &str,
    comps: usize,
    values: impl Iterator<Item = String>,
) {
    let _ = writeln!(
        s,
        "<DataArray type=\"{kind}\" Name=\"{name}\" NumberOfComponents=\"{comps}\" format=\"ascii\">"
    );
    for v in values {
        s.push_str(&v);
        s.push('\n');
    }
    s.push_str("</DataArray>\n");
}

fn xyz(v: &[f64; 3]) -> String {
    format!("{:.9e} {:.9e} {:.9e}", v[0], v[1], v[2])
}

/// The VTK XML text of one frame: position, velocity, pressure, free-surface flag and the
/// kernel-estimated density.
pub fn vtu(f: &Frame) -> String {
    let n = f.pos.len();
    let mut s = String::with_capacity(n * 160);
    s.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n");
    let _ = writeln!(s, "<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">");
    s.push_str("<Points>\n");
    data_array(&mut s, "Float64", "position", 3, f.pos.iter().map(xyz));
    s.push_str("</Points>\n<PointData Scalars=\"pressure\" Vectors=\"velocity\">\n");
    data_array(&mut s, "Float64", "velocity", 3, f.vel.iter().map(xyz));
    let scalars = |v: &[f64]| {
        v.iter()
            .map(|p| format!("{p:.9e}"))
            .collect::<Vec<_>>()
            .into_iter()
    };
    data_array(&mut s, "Float64", "pressure", 1, scalars(&f.pressure));
    data_array(
        &mut s,
        "UInt8",
        "free_surface",
        1,
        f.surface.iter().map(|&b| u8::from(b).to_string()),
    );
    data_array(&mut s, "Float64", "density", 1, scalars(&f.density));
    s.push_str("</PointData>\n<Cells>\n");
    data_array(
        &mut s,
        "Int64",
        "connectivity",
        1,
        (0..n).map(|i| i.to_string()),
    );
    data_array(
        &mut s,
        "Int64",
        "offsets",
        1,
        (1..=n).map(|i| i.to_string()),
    );
    // VTK_VERTEX = 1.
    data_array(&mut s, "UInt8", "types", 1, (0..n).map(|_| "1".to_string()));
    s.push_str("</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    s
}
