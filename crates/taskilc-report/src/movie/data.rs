//! A movie's data as the player's script reads them (`player/ui.js`): JSON, with the arrays
//! as little-endian float32 in base64.

use super::chain::chain_data;
use super::frames::Movie;
use base64::Engine;
use nalgebra::Vector3;
use serde_json::{Value, json};

impl Movie {
    /// The data the page's script reads (`player/ui.js`), arrays as base64 float32.
    pub fn data_json(&self) -> Value {
        let vectors = |v: &[Vector3<f64>]| f32_base64(v.iter().flat_map(|p| p.iter().copied()));
        json!({
            "version": 1,
            "title": self.title,
            "subtitle": self.subtitle,
            "note": self.note,
            "recorded": self.recorded,
            "dof": self.robot.dof(),
            "task": self.task,
            "planar": self.planar,
            "chain": chain_data(&self.robot),
            "paper_height_m": self.paper_height_m,
            "lambda_d_n": self.lambda_d_n,
            "t_end_s": self.times.last().copied().unwrap_or(0.0),
            "motion_end_s": self.motion_end_s,
            "frames": self.times.len(),
            "times": f32_base64(self.times.iter().copied()),
            "desired": vectors(&self.desired),
            "pen_down": self.pen_down.as_ref().map(|p| base64_of(p)),
            "trials": self.trials.iter().map(|t| json!({
                "trial": t.trial,
                "rms_error_m": t.rms_error_m,
                "q": f32_base64(t.q.iter().copied()),
                "x": vectors(&t.x),
                "lambda": t.lambda.as_ref().map(|l| f32_base64(l.iter().copied())),
                "contact": t.contact.as_ref().map(|c| base64_of(c)),
            })).collect::<Vec<_>>(),
            "convergence": self.convergence.iter()
                .map(|(trial, e)| json!({"trial": trial, "rms_error_m": e}))
                .collect::<Vec<_>>(),
        })
    }
}

/// Little-endian float32 of `values`, base64.
pub fn f32_base64(values: impl Iterator<Item = f64>) -> String {
    let bytes: Vec<u8> = values.flat_map(|v| (v as f32).to_le_bytes()).collect();
    base64_of(&bytes)
}

fn base64_of(bytes: &[u8]) -> String {
    base64::engine::general_purpose::STANDARD.encode(bytes)
}
