//! Figures and an interactive replay for swarmfield plans.
//!
//! This crate draws plans described by its own small input model, [`SceneView`] (the CLI
//! converts the planner's results into it), so it does not depend on the planner:
//!
//! * [`plot_scene`], [`plot_compare`] and [`plot_convergence`] write static figures as PNG or
//!   SVG (chosen by the file extension) with plotters and an embedded DejaVu Sans font;
//! * [`render_html`] and [`write_html`] produce one self-contained HTML page that replays the
//!   flight in the browser (orbit camera, play/pause, time slider, separation readout), with no
//!   request to any other host.
//!
//! Files are written atomically: rendered to a temporary file in the same directory, then
//! renamed over the destination.
//!
//! ```
//! use swarmfield_viz::{demo_scene, plot_scene, write_html};
//!
//! let scene = demo_scene(5, 400);
//! let dir = tempfile::tempdir()?;
//! plot_scene(&scene, &dir.path().join("scene.svg"), (1200, 600))?;
//! write_html(&scene, &dir.path().join("replay.html"))?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod bounds;
mod decimate;
mod demo;
mod error;
mod font;
mod html;
mod model;
mod output;
mod palette;
mod plot;

pub use demo::{DEMO_SAMPLE_DT_S, demo_scene};
pub use error::VizError;
pub use html::{render_html, write_html};
pub use model::{DEFAULT_GOAL_TOLERANCE, DroneView, ObstacleView, SceneView};
pub use output::check_image_path;
pub use plot::{plot_compare, plot_convergence, plot_scene};
