//! An animated GIF of a run (`flexarm simulate --animate`): frame `f` shows the state at
//! the sample nearest `t_0 + f / fps`, for `f = 0 … ⌊(t_end − t_0) fps⌋` (both ends of the
//! run included). Each frame draws the deflected links from the mode shapes ([`ArmGeometry`],
//! the kinematics of the generated `tip_positions`), the hubs, the payload, the trace of the
//! tip so far, the time and the motor torques; a deflection scale other than 1 is stated in
//! the frame. The frames are drawn with plotters into RGB buffers and quantised to 256
//! colours in parallel, then written in order by the `gif` crate's encoder.
//!
//! GIF frame delays are whole centiseconds: a frame is shown for `round(100 / fps)` cs, so
//! playback is in real time when `100 / fps` is whole (25 fps: 4 cs).

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use plotters::prelude::*;
use rayon::prelude::*;

use super::arm::{
    deflection_note, draw_arm, draw_heading, plane_chart, ArmDrawing, ArmError, ArmGeometry,
    ArmShape, Bodies, Pen, View,
};
use super::text::Typeset;
use super::{colour, register_fonts, DrawError, PlotError};
use crate::simulate::Trajectory;

/// The frame rates accepted, frames per second (a GIF delay of 2 … 100 cs).
pub const FRAME_RATES: std::ops::RangeInclusive<u32> = 1..=50;

/// The frame widths and heights accepted, px.
pub const FRAME_SIDES: std::ops::RangeInclusive<u32> = 160..=3840;

/// At most this many points in the drawn tip trace.
const MAX_TRACE_POINTS: usize = 1500;

/// What to draw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnimationOptions {
    /// Frames per simulated second (and per second of playback, see the module doc).
    pub fps: u32,
    /// The modal coordinates are drawn multiplied by this factor (1: to scale).
    pub deflection_scale: f64,
    /// Frame width and height, px.
    pub size: (u32, u32),
}

impl Default for AnimationOptions {
    /// 25 fps, deflection to scale, 720 × 540 px.
    fn default() -> Self {
        AnimationOptions {
            fps: 25,
            deflection_scale: 1.0,
            size: (720, 540),
        }
    }
}

/// Why an animation was not written.
#[derive(Debug, thiserror::Error)]
pub enum AnimationError {
    /// The frame rate is outside [`FRAME_RATES`].
    #[error("--fps must be a whole number of frames per second from 1 to 50, got {fps}")]
    FrameRate {
        /// The rate given.
        fps: u32,
    },
    /// The deflection scale is not a positive finite number.
    #[error("--scale must be a positive finite factor, got {scale}")]
    DeflectionScale {
        /// The scale given.
        scale: f64,
    },
    /// A frame side is outside [`FRAME_SIDES`].
    #[error(
        "--size must be WIDTHxHEIGHT with each side from 160 to 3840 px, got {width}x{height}"
    )]
    Size {
        /// Width given, px.
        width: u32,
        /// Height given, px.
        height: u32,
    },
    /// The run has no samples.
    #[error("the run has no samples to animate")]
    EmptyRun,
    /// The arm could not be drawn at a sample.
    #[error("cannot draw the arm at t = {time} s: {source}")]
    Arm {
        /// Time of the sample, s.
        time: f64,
        /// Why.
        #[source]
        source: ArmError,
    },
    /// The GIF file could not be created.
    #[error("cannot create {path}: {message}")]
    Create {
        /// The file.
        path: PathBuf,
        /// The operating system's or encoder's message.
        message: String,
    },
    /// A frame could not be drawn or written.
    #[error(transparent)]
    Draw(#[from] PlotError),
}

impl AnimationOptions {
    /// Checks the options (see [`AnimationError`]).
    pub fn validate(&self) -> Result<(), AnimationError> {
        if !FRAME_RATES.contains(&self.fps) {
            return Err(AnimationError::FrameRate { fps: self.fps });
        }
        if !(self.deflection_scale.is_finite() && self.deflection_scale > 0.0) {
            return Err(AnimationError::DeflectionScale {
                scale: self.deflection_scale,
            });
        }
        let (width, height) = self.size;
        if !(FRAME_SIDES.contains(&width) && FRAME_SIDES.contains(&height)) {
            return Err(AnimationError::Size { width, height });
        }
        Ok(())
    }

    /// The GIF frame delay `round(100 / fps)`, cs.
    pub fn frame_delay_cs(&self) -> u32 {
        (100 + self.fps / 2) / self.fps
    }
}

/// What was written.
#[derive(Clone, Debug, PartialEq)]
pub struct AnimationSummary {
    /// The file.
    pub path: PathBuf,
    /// Number of frames.
    pub frames: usize,
    /// Display time of each frame, cs.
    pub frame_delay_cs: u32,
    /// File size, bytes.
    pub bytes: u64,
}

/// The sample shown in each frame: the sample nearest `t_0 + f / fps` for
/// `f = 0 … ⌊(t_end − t_0) fps⌋` (a round-off of 1e-9 frames counts as whole).
pub fn frame_samples(time: &[f64], fps: u32) -> Vec<usize> {
    let (Some(&start), Some(&end)) = (time.first(), time.last()) else {
        return Vec::new();
    };
    let rate = f64::from(fps);
    let last_frame = ((end - start) * rate + 1e-9).floor().max(0.0) as usize;
    (0..=last_frame)
        .map(|frame| {
            let target = start + frame as f64 / rate;
            let after = time.partition_point(|&t| t < target).min(time.len() - 1);
            match after.checked_sub(1) {
                Some(before) if target - time[before] <= time[after] - target => before,
                _ => after,
            }
        })
        .collect()
}

/// What every frame shares.
struct Scene<'a, const D: usize> {
    trajectory: &'a Trajectory<D>,
    /// The drawn arm at every frame.
    shapes: Vec<ArmShape>,
    /// The drawn tip at every sample.
    tips: Vec<(f64, f64)>,
    view: View,
    title: &'a str,
    scale_note: String,
    payload: bool,
}

impl<const D: usize> Scene<'_, D> {
    /// Draws frame `frame` (showing sample `sample`).
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
        frame: usize,
        sample: usize,
    ) -> Result<(), DrawError> {
        root.fill(&WHITE)?;
        let torque = self.trajectory.torque[sample];
        let state = format!(
            "t = {:.2} s    τ1 = {:+.3} N m    τ2 = {:+.3} N m",
            self.trajectory.time[sample], torque[0], torque[1]
        );
        let body = draw_heading(root, self.title, &[state, self.scale_note.clone()])?;
        let mut chart = plane_chart(&body, &self.view, "")?;
        let stride = (sample + 1).div_ceil(MAX_TRACE_POINTS).max(1);
        let trace: Vec<(f64, f64)> = self.tips[..=sample]
            .iter()
            .step_by(stride)
            .chain(std::iter::once(&self.tips[sample]))
            .copied()
            .collect();
        chart.draw_series(LineSeries::new(trace, colour(2).stroke_width(1)))?;
        draw_arm(
            &mut chart,
            &ArmDrawing {
                shape: self.shapes[frame].clone(),
                pen: Pen::solid(colour(1), 2),
                bodies: Bodies::Shown {
                    payload: self.payload,
                },
            },
        )?;
        Ok(())
    }
}

/// Writes the animation of `trajectory` to `path` (see the module doc); `title` heads every
/// frame and `payload` says whether the arm carries a payload (drawn as a disc).
pub fn write_animation<const D: usize>(
    path: &Path,
    geometry: &ArmGeometry,
    trajectory: &Trajectory<D>,
    title: &str,
    payload: bool,
    options: &AnimationOptions,
) -> Result<AnimationSummary, AnimationError> {
    options.validate()?;
    register_fonts()?;
    let samples = frame_samples(&trajectory.time, options.fps);
    if samples.is_empty() {
        return Err(AnimationError::EmptyRun);
    }
    let scale = options.deflection_scale;
    let shape_at = |sample: usize| {
        geometry
            .shape(&trajectory.q[sample], scale)
            .map_err(|source| AnimationError::Arm {
                time: trajectory.time[sample],
                source,
            })
    };
    let shapes: Vec<ArmShape> = samples
        .iter()
        .map(|&k| shape_at(k))
        .collect::<Result<_, _>>()?;
    let tips: Vec<(f64, f64)> = (0..trajectory.len())
        .map(|k| shape_at(k).map(|shape| shape.tip()))
        .collect::<Result<_, _>>()?;
    let reach = shapes.iter().flat_map(ArmShape::points).chain(&tips);
    let view = View::around(reach, 0.0).ok_or(AnimationError::EmptyRun)?;
    let margin = 0.05 * (view.x_max - view.x_min).max(view.y_max - view.y_min);
    let view = View::around(
        [(view.x_min, view.y_min), (view.x_max, view.y_max)].iter(),
        margin,
    )
    .ok_or(AnimationError::EmptyRun)?;
    let scale_note = deflection_note(scale);
    let scene = Scene {
        trajectory,
        shapes,
        tips,
        view,
        title,
        scale_note,
        payload,
    };

    encode(path, &scene, &samples, options)?;
    let bytes = std::fs::metadata(path)
        .map_err(|error| AnimationError::Create {
            path: path.to_path_buf(),
            message: error.to_string(),
        })?
        .len();
    Ok(AnimationSummary {
        path: path.to_path_buf(),
        frames: samples.len(),
        frame_delay_cs: options.frame_delay_cs(),
        bytes,
    })
}

/// Frames drawn and quantised in parallel at a time; the encoder writes each batch in order.
const FRAMES_PER_BATCH: usize = 16;

/// The colour quantiser's speed (1 … 30, fastest): the frames have a few flat colours, so 30
/// loses nothing visible, and the 126 frames of a 5 s run took 2.5 s of user CPU time at 30
/// against 4.4 s at the `gif` crate's suggested 10 (dev build).
const QUANTISER_SPEED: i32 = 30;

/// Draws every frame into an RGB buffer, quantises it to a 256-colour palette (both in
/// parallel, a batch at a time) and writes the frames in order to the GIF file, looping.
fn encode<const D: usize>(
    path: &Path,
    scene: &Scene<'_, D>,
    samples: &[usize],
    options: &AnimationOptions,
) -> Result<(), AnimationError> {
    let failed = |message: String| AnimationError::Create {
        path: path.to_path_buf(),
        message,
    };
    let (width, height) = options.size;
    // FRAME_SIDES keeps both sides within a GIF's u16.
    let (gif_width, gif_height) = (width as u16, height as u16);
    let file = std::fs::File::create(path).map_err(|error| failed(error.to_string()))?;
    let mut encoder = gif::Encoder::new(BufWriter::new(file), gif_width, gif_height, &[])
        .map_err(|error| failed(error.to_string()))?;
    encoder
        .set_repeat(gif::Repeat::Infinite)
        .map_err(|error| failed(error.to_string()))?;
    let delay = options.frame_delay_cs() as u16;
    for (batch, batch_samples) in samples.chunks(FRAMES_PER_BATCH).enumerate() {
        let frames: Vec<gif::Frame<'static>> = batch_samples
            .par_iter()
            .enumerate()
            .map(|(offset, &sample)| {
                let mut rgb = vec![255u8; 3 * width as usize * height as usize];
                {
                    let root = Typeset::raster(BitMapBackend::with_buffer(&mut rgb, options.size))
                        .into_area();
                    scene.draw(&root, batch * FRAMES_PER_BATCH + offset, sample)?;
                    root.present()?;
                }
                let mut frame =
                    gif::Frame::from_rgb_speed(gif_width, gif_height, &rgb, QUANTISER_SPEED);
                frame.delay = delay;
                Ok(frame)
            })
            .collect::<Result<_, DrawError>>()
            .map_err(|error| AnimationError::Draw(error.in_file(path)))?;
        for frame in &frames {
            encoder
                .write_frame(frame)
                .map_err(|error| failed(error.to_string()))?;
        }
    }
    encoder
        .into_inner()
        .and_then(|mut file| file.flush())
        .map_err(|error| failed(error.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_cover_the_run_from_its_first_to_its_last_sample() {
        // 5 s at 1 ms, 25 fps: frames at 0, 0.04, …, 5 s.
        let time: Vec<f64> = (0..=5000).map(|k| k as f64 * 1e-3).collect();
        let samples = frame_samples(&time, 25);
        assert_eq!(samples.len(), 126);
        assert_eq!(samples[0], 0);
        assert_eq!(samples[1], 40);
        assert_eq!(samples[125], 5000);
        assert!(samples.windows(2).all(|pair| pair[1] - pair[0] == 40));
    }

    #[test]
    fn a_frame_shows_the_nearest_sample() {
        let time = [0.0, 0.2, 0.7, 1.0];
        // fps 2: targets 0, 0.5, 1 s; 0.5 s is nearer 0.7 s than 0.2 s.
        assert_eq!(frame_samples(&time, 2), [0, 2, 3]);
        // fps 4: 0.25 s is nearest 0.2 s, 0.75 s nearest 0.7 s.
        assert_eq!(frame_samples(&time, 4), [0, 1, 2, 2, 3]);
        assert!(frame_samples(&[], 25).is_empty());
    }

    #[test]
    fn options_outside_their_ranges_are_refused() {
        let good = AnimationOptions::default();
        assert!(good.validate().is_ok());
        for (options, text) in [
            (AnimationOptions { fps: 0, ..good }, "--fps"),
            (AnimationOptions { fps: 51, ..good }, "--fps"),
            (
                AnimationOptions {
                    deflection_scale: 0.0,
                    ..good
                },
                "--scale",
            ),
            (
                AnimationOptions {
                    deflection_scale: f64::NAN,
                    ..good
                },
                "--scale",
            ),
            (
                AnimationOptions {
                    size: (100, 540),
                    ..good
                },
                "--size",
            ),
        ] {
            let error = options.validate().expect_err("refused");
            assert!(error.to_string().contains(text), "{error}");
        }
    }
}
