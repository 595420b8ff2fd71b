//! Output files: the image format chosen by extension, and atomic writes.
//!
//! Every file is rendered into a temporary file in the destination directory and then renamed
//! over the destination, so a reader never sees a half-written figure and a failed render leaves
//! any previous file in place.

use std::io::Write;
use std::path::{Path, PathBuf};

use tempfile::NamedTempFile;

use crate::error::VizError;

/// The image formats the static figures can be written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ImageFormat {
    /// Portable Network Graphics (raster).
    Png,
    /// Scalable Vector Graphics.
    Svg,
}

impl ImageFormat {
    /// The format named by `path`'s extension (case-insensitive).
    pub(crate) fn from_path(path: &Path) -> Result<Self, VizError> {
        let ext = path.extension().map(|e| e.to_string_lossy().into_owned()).unwrap_or_default();
        match ext.to_ascii_lowercase().as_str() {
            "png" => Ok(Self::Png),
            "svg" => Ok(Self::Svg),
            _ => Err(VizError::UnsupportedExtension { path: path.to_path_buf(), ext }),
        }
    }
}

/// Checks that `path` names an image format the figures can be written in (`.png` or `.svg`,
/// case-insensitive), so that a caller can refuse a bad name before any work.
///
/// ```
/// use std::path::Path;
/// assert!(swarmfield_viz::check_image_path(Path::new("out/scene.SVG")).is_ok());
/// let err = swarmfield_viz::check_image_path(Path::new("scene.jpg")).unwrap_err();
/// assert!(err.to_string().contains("use .png or .svg"));
/// ```
///
/// # Errors
/// [`VizError::UnsupportedExtension`] for any other extension, or none.
pub fn check_image_path(path: &Path) -> Result<(), VizError> {
    ImageFormat::from_path(path).map(drop)
}

/// The directory a temporary file for `path` must live in (same file system as `path`).
fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> VizError + '_ {
    move |source| VizError::Io { path: path.to_path_buf(), source }
}

/// Creates a temporary file next to `path` whose name ends in `suffix`, lets `fill` write it
/// (by path), then renames it to `path`.
pub(crate) fn write_via_temp_path(
    path: &Path,
    suffix: &str,
    fill: impl FnOnce(&Path) -> Result<(), VizError>,
) -> Result<(), VizError> {
    let dir = parent_dir(path);
    let tmp = builder().suffix(suffix).tempfile_in(&dir).map_err(io_err(&dir))?;
    fill(tmp.path())?;
    persist(tmp, path)
}

/// Writes `bytes` to `path` atomically.
pub(crate) fn write_bytes_atomically(path: &Path, bytes: &[u8]) -> Result<(), VizError> {
    let dir = parent_dir(path);
    let mut tmp = builder().tempfile_in(&dir).map_err(io_err(&dir))?;
    tmp.write_all(bytes).map_err(io_err(tmp.path()))?;
    tmp.as_file().sync_all().map_err(io_err(tmp.path()))?;
    persist(tmp, path)
}

/// Temporary files are hidden, and readable by others once renamed like any ordinary output
/// file (tempfile's default is owner-only, which would surprise a user sharing figures).
fn builder<'b>() -> tempfile::Builder<'static, 'b> {
    let mut b = tempfile::Builder::new();
    b.prefix(".swarmfield-viz-");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(0o644));
    }
    b
}

fn persist(tmp: NamedTempFile, path: &Path) -> Result<(), VizError> {
    tmp.persist(path).map_err(|e| VizError::Io { path: path.to_path_buf(), source: e.error })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extensions() {
        assert_eq!(ImageFormat::from_path(Path::new("a/b.PNG")).unwrap(), ImageFormat::Png);
        assert_eq!(ImageFormat::from_path(Path::new("b.svg")).unwrap(), ImageFormat::Svg);
        for bad in ["b.jpg", "noext", "a.png.gz"] {
            let err = ImageFormat::from_path(Path::new(bad));
            assert!(matches!(err, Err(VizError::UnsupportedExtension { .. })), "{bad}");
        }
    }

    #[test]
    fn atomic_write_replaces_and_leaves_no_temp() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.txt");
        write_bytes_atomically(&path, b"one").unwrap();
        write_bytes_atomically(&path, b"two").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(&path).unwrap().permissions().mode();
            assert_eq!(mode & 0o777, 0o644);
        }
    }

    #[test]
    fn failed_fill_leaves_destination_untouched() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("keep.png");
        std::fs::write(&path, b"old").unwrap();
        let res = write_via_temp_path(&path, ".png", |_| Err(VizError::draw("boom")));
        assert!(res.is_err());
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn missing_directory_is_an_io_error() {
        let res = write_bytes_atomically(Path::new("/nonexistent-dir-xyz/a.html"), b"x");
        assert!(matches!(res, Err(VizError::Io { .. })));
    }
}
