//! BVH text from a [`Clip`]: deterministic (same clip, same bytes), keeping
//! each joint's channel list and order, `OFFSET`s, `End Site`s and every root.
//!
//! Numbers: fixed 9 decimals with trailing zeros trimmed (`5.7945`, `0`,
//! `-12.5`). Rotations are written in degrees, so the rounding error is at
//! most 5e-10 degrees (8.7e-12 rad) or 5e-10 file units, far inside the
//! 1e-6 read-write-read contract. Shortest round-trip formatting was
//! rejected: a degree value that went through radians prints as 17-digit
//! noise (`5.794499999999999`), while fixed decimals give the file back as
//! it was and make `write` a fixed point after one read-write cycle.
//! Magnitudes of 1e15 and above use Rust's shortest exponent form (`1e300`).

use crate::motion::skeleton::{Joint, Skeleton};
use crate::motion::Clip;
use std::fmt::Write as _;

/// The whole file as text with `\n` line endings and tab indentation.
pub fn write(clip: &Clip) -> String {
    let skeleton = &clip.skeleton;
    let order = write_order(skeleton);
    let mut out = String::with_capacity(64 * skeleton.joints.len() + 8 * clip.values.len());
    out.push_str("HIERARCHY\n");
    for step in &order.steps {
        match *step {
            Step::Open(j, depth) => open_joint(&mut out, j, &skeleton.joints[j], depth),
            Step::Close(j, depth) => {
                if let Some(end) = skeleton.joints[j].end_site {
                    indent(&mut out, depth + 1);
                    out.push_str("End Site\n");
                    indent(&mut out, depth + 1);
                    out.push_str("{\n");
                    indent(&mut out, depth + 2);
                    out.push_str("OFFSET");
                    push_triple(&mut out, end);
                    indent(&mut out, depth + 1);
                    out.push_str("}\n");
                }
                indent(&mut out, depth);
                out.push_str("}\n");
            }
        }
    }
    let width = clip.channel_count();
    let frame_count = clip.frame_count();
    let _ = writeln!(out, "MOTION\nFrames: {frame_count}");
    let _ = writeln!(out, "Frame Time: {}", clip.frame_time_secs);
    // Columns in the order the hierarchy is written, which is the row order
    // a reader expects; equal to `0..width` for any parsed clip.
    let columns: Vec<(Option<usize>, bool)> = order
        .joints
        .iter()
        .flat_map(|&j| {
            let joint = &skeleton.joints[j];
            joint.channels.iter().enumerate().map(move |(k, c)| {
                let column = joint.first_channel + k;
                (Some(column).filter(|&c| c < width), c.is_rotation())
            })
        })
        .collect();
    for f in 0..frame_count {
        let row = &clip.values[f * width..(f + 1) * width];
        for (i, &(column, is_rotation)) in columns.iter().enumerate() {
            if i > 0 {
                out.push(' ');
            }
            // A hand-built clip with inconsistent `first_channel`s writes 0
            // there rather than panicking; parsed clips never hit this.
            let v = column.map_or(0.0, |c| row[c]);
            push_number(&mut out, if is_rotation { v.to_degrees() } else { v });
        }
        out.push('\n');
    }
    out
}

enum Step {
    Open(usize, usize),
    Close(usize, usize),
}

struct Order {
    steps: Vec<Step>,
    /// Joints in the order they are opened.
    joints: Vec<usize>,
}

/// Depth-first from each root in index order, children in index order,
/// iteratively (no recursion depth limit). Joints whose parent chain never
/// reaches a root (a bad parent index or a cycle in a hand-built skeleton)
/// are written as extra roots, so every channel still lands in the file.
fn write_order(skeleton: &Skeleton) -> Order {
    let n = skeleton.joints.len();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut roots = Vec::new();
    for (j, joint) in skeleton.joints.iter().enumerate() {
        match joint.parent {
            Some(p) if p < n && p != j => children[p].push(j),
            _ => roots.push(j),
        }
    }
    let mut visited = vec![false; n];
    let mut order = Order {
        steps: Vec::with_capacity(2 * n),
        joints: Vec::with_capacity(n),
    };
    let starts = roots.into_iter().chain(0..n);
    let mut stack: Vec<Step> = Vec::new();
    for start in starts {
        if visited[start] {
            continue;
        }
        stack.push(Step::Open(start, 0));
        while let Some(step) = stack.pop() {
            match step {
                Step::Open(j, depth) => {
                    if visited[j] {
                        continue;
                    }
                    visited[j] = true;
                    order.joints.push(j);
                    order.steps.push(Step::Open(j, depth));
                    stack.push(Step::Close(j, depth));
                    for &c in children[j].iter().rev() {
                        stack.push(Step::Open(c, depth + 1));
                    }
                }
                close => order.steps.push(close),
            }
        }
    }
    order
}

fn open_joint(out: &mut String, index: usize, joint: &Joint, depth: usize) {
    indent(out, depth);
    out.push_str(if depth == 0 { "ROOT " } else { "JOINT " });
    push_name(out, index, &joint.name);
    out.push('\n');
    indent(out, depth);
    out.push_str("{\n");
    indent(out, depth + 1);
    out.push_str("OFFSET");
    push_triple(out, joint.offset);
    indent(out, depth + 1);
    let _ = write!(out, "CHANNELS {}", joint.channels.len());
    for c in &joint.channels {
        out.push(' ');
        out.push_str(c.bvh_name());
    }
    out.push('\n');
}

/// Names are the rest of their line when read back, so line breaks, other
/// control characters and braces (which the reader splits on) become `_`.
fn push_name(out: &mut String, index: usize, name: &str) {
    let name = name.trim();
    if name.is_empty() {
        let _ = write!(out, "joint{index}");
        return;
    }
    out.extend(name.chars().map(|c| {
        if c.is_control() || c == '{' || c == '}' {
            '_'
        } else {
            c
        }
    }));
}

fn push_triple(out: &mut String, v: [f64; 3]) {
    for x in v {
        out.push(' ');
        push_number(out, x);
    }
    out.push('\n');
}

fn indent(out: &mut String, depth: usize) {
    out.extend(std::iter::repeat_n('\t', depth));
}

/// See the module notes for why 9 fixed decimals.
pub(crate) fn push_number(out: &mut String, v: f64) {
    if !v.is_finite() || v.abs() >= 1e15 {
        // Non-finite values cannot come from the parser; written as Rust
        // spells them so a reader reports them instead of misreading them.
        let _ = write!(out, "{v:e}");
        return;
    }
    let start = out.len();
    let _ = write!(out, "{v:.9}");
    let trimmed = out[start..]
        .trim_end_matches('0')
        .trim_end_matches('.')
        .len();
    out.truncate(start + trimmed);
    if &out[start..] == "-0" {
        out.truncate(start);
        out.push('0');
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn number(v: f64) -> String {
        let mut s = String::new();
        push_number(&mut s, v);
        s
    }

    #[test]
    fn numbers_are_trimmed_fixed_decimals() {
        assert_eq!(number(0.0), "0");
        assert_eq!(number(-0.0), "0");
        assert_eq!(number(-1e-12), "0");
        assert_eq!(number(5.794499999999999), "5.7945");
        assert_eq!(number(-12.5), "-12.5");
        assert_eq!(number(100.0), "100");
        assert_eq!(number(1e-9), "0.000000001");
        assert_eq!(number(1e300), "1e300");
        assert_eq!(number(0.0333333), "0.0333333");
    }
}
