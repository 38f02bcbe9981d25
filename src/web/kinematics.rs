//! World positions of every joint and end site of a BVH file, for the
//! browser suite's comparison with three.js `BVHLoader`
//! (`tests/e2e/threejs.test.mjs`): an independent implementation of the same
//! forward kinematics.

use super::{core_error, js_error, set};
use crate::motion::kinematics::{pose_into, Pose};
use js_sys::{Array, Float64Array, Object, Uint32Array, Uint8Array};
use wasm_bindgen::prelude::*;

/// Parses `bytes` and returns `{jointNames, parents, positionAxes, offsets,
/// endSiteJoints, frameCount, pointCount, positions}`: `parents[j]` is the
/// parent index or -1 (as u32::MAX); `positionAxes[j]` has bit 0/1/2 set for
/// each X/Y/Z position channel of joint j (ours replace that offset
/// component; three.js adds to it); `offsets` is 3 per joint; `endSiteJoints`
/// lists the joints with an `End Site`, in joint order; `positions` holds, per
/// frame, the joints then those end sites, 3 values each, in file units.
#[wasm_bindgen(js_name = worldPositions)]
pub fn world_positions(name: &str, bytes: &[u8]) -> Result<Object, JsValue> {
    let clip = crate::motion::bvh::parse_bytes(name, bytes)
        .map_err(core_error)?
        .clip;
    let joints = &clip.skeleton.joints;
    let end_site_joints: Vec<u32> = (0..joints.len() as u32)
        .filter(|&j| joints[j as usize].end_site.is_some())
        .collect();
    let points = joints.len() + end_site_joints.len();
    let mut positions = Vec::with_capacity(clip.frame_count() * points * 3);
    let mut pose = Pose::with_capacity_for(&clip.skeleton);
    for frame in 0..clip.frame_count() {
        pose_into(&clip, frame, &mut pose);
        for p in pose.joint_positions() {
            positions.extend_from_slice(&[p.x, p.y, p.z]);
        }
        for &j in &end_site_joints {
            let p = pose.end_site_positions[j as usize]
                .ok_or_else(|| js_error("web.kinematics", "end site without a position"))?;
            positions.extend_from_slice(&[p.x, p.y, p.z]);
        }
    }
    let names = Array::new();
    for joint in joints {
        names.push(&joint.name.as_str().into());
    }
    let parents: Vec<u32> = joints
        .iter()
        .map(|j| j.parent.map_or(u32::MAX, |p| p as u32))
        .collect();
    let position_axes: Vec<u8> = joints
        .iter()
        .map(|j| {
            j.channels
                .iter()
                .filter(|c| !c.is_rotation())
                .fold(0u8, |mask, c| mask | (1 << c.axis()))
        })
        .collect();
    let offsets: Vec<f64> = joints.iter().flat_map(|j| j.offset).collect();
    let out = Object::new();
    set(&out, "jointNames", &names);
    set(&out, "parents", &Uint32Array::from(parents.as_slice()));
    set(
        &out,
        "positionAxes",
        &Uint8Array::from(position_axes.as_slice()),
    );
    set(&out, "offsets", &Float64Array::from(offsets.as_slice()));
    set(
        &out,
        "endSiteJoints",
        &Uint32Array::from(end_site_joints.as_slice()),
    );
    set(&out, "frameCount", &(clip.frame_count() as u32).into());
    set(&out, "pointCount", &(points as u32).into());
    set(&out, "positions", &Float64Array::from(positions.as_slice()));
    Ok(out)
}
