// Test page for tests/e2e/threejs.test.mjs: world positions of every joint
// and end site, frame by frame, from three.js BVHLoader (an independent BVH
// implementation) and from our kinematics (wasm worldPositions).
//
// three's conventions, and how they are met:
// - Rotation channels: each one multiplies the keyframe quaternion in file
//   order (R = R(c0) R(c1) R(c2)), the same convention as ours; taken as is.
// - Position channels: three animates bone.position = OFFSET + channel value
//   (every bone, axes without a channel stay at OFFSET). Ours *replaces* the
//   offset component a position channel names (src/motion/kinematics.rs: in the
//   Bandai Namco files every joint has position channels equal to its
//   offset, so adding would double each bone). The comparison subtracts the
//   offset component from three's track on exactly those axes; rotations,
//   hierarchy, end sites and matrix composition stay three's.
// - End sites are bones named 'ENDSITE' hanging off their joint, unanimated.
// - Keyframe values are Float32Array (about 1e-5 of a 100-unit value).
// Values are read from the tracks directly (no AnimationMixer, whose float32
// times could interpolate between frames).
import { BVHLoader } from '/node_modules/three/examples/jsm/loaders/BVHLoader.js';
import init, * as wasm from '/pkg/stylefilter.js';

const ready = init();

/** Fetches `url`, compares every frame; resolves to a summary. */
async function compare(url) {
  await ready;
  const response = await fetch(url);
  if (!response.ok) throw new Error(`fetching ${url}: HTTP ${response.status}`);
  const bytes = new Uint8Array(await response.arrayBuffer());
  const name = url.split('/').pop();
  const ours = wasm.worldPositions(name, bytes);
  const { skeleton, clip } = new BVHLoader().parse(new TextDecoder().decode(bytes));

  const bones = skeleton.bones;
  const jointBones = bones.filter((b) => b.name !== 'ENDSITE' || b.children.length > 0);
  const endBones = bones.filter((b) => b.name === 'ENDSITE' && b.children.length === 0);
  if (jointBones.length !== ours.jointNames.length) {
    throw new Error(`${name}: three has ${jointBones.length} joints, ours ${ours.jointNames.length}`);
  }
  jointBones.forEach((b, j) => {
    if (b.name !== ours.jointNames[j]) throw new Error(`${name}: joint ${j} is ${b.name} in three, ${ours.jointNames[j]} in ours`);
  });
  // Our end sites are listed in joint order; three's hang off the same joints.
  const endByJoint = new Map(endBones.map((b) => [jointBones.indexOf(b.parent), b]));
  const endSites = Array.from(ours.endSiteJoints, (j) => {
    const b = endByJoint.get(j);
    if (!b) throw new Error(`${name}: no three end site under ${ours.jointNames[j]}`);
    return b;
  });
  if (endSites.length !== endBones.length) throw new Error(`${name}: three has ${endBones.length} end sites, ours ${endSites.length}`);

  // One position and one quaternion track per joint, in bone order.
  const tracks = new Map(clip.tracks.map((t) => [t.name, t]));
  const trackOf = (j, property) => {
    const track = clip.tracks[2 * j + (property === 'position' ? 0 : 1)];
    if (!track || track.name !== `${jointBones[j].name}.${property}`) {
      // Fall back to lookup by name where order differs.
      const byName = tracks.get(`${jointBones[j].name}.${property}`);
      if (!byName) throw new Error(`${name}: no ${property} track for ${jointBones[j].name}`);
      return byName;
    }
    return track;
  };
  const positionTracks = jointBones.map((_, j) => trackOf(j, 'position').values);
  const quaternionTracks = jointBones.map((_, j) => trackOf(j, 'quaternion').values);

  const points = [...jointBones, ...endSites];
  const root = bones[0];
  let maxDiff = 0;
  let worst = null;
  const world = root.position.clone();
  for (let f = 0; f < ours.frameCount; f++) {
    jointBones.forEach((bone, j) => {
      const p = positionTracks[j];
      const xyz = [p[3 * f], p[3 * f + 1], p[3 * f + 2]];
      for (let axis = 0; axis < 3; axis++) {
        if (ours.positionAxes[j] & (1 << axis)) xyz[axis] -= ours.offsets[3 * j + axis];
      }
      bone.position.set(...xyz);
      const q = quaternionTracks[j];
      bone.quaternion.set(q[4 * f], q[4 * f + 1], q[4 * f + 2], q[4 * f + 3]);
    });
    root.updateMatrixWorld(true);
    points.forEach((bone, i) => {
      world.setFromMatrixPosition(bone.matrixWorld);
      const k = (f * ours.pointCount + i) * 3;
      const d = Math.max(
        Math.abs(world.x - ours.positions[k]),
        Math.abs(world.y - ours.positions[k + 1]),
        Math.abs(world.z - ours.positions[k + 2]),
      );
      if (!(d <= maxDiff)) {
        maxDiff = Number.isNaN(d) ? Infinity : d;
        worst = { frame: f, point: i < jointBones.length ? bone.name : `${ours.jointNames[ours.endSiteJoints[i - jointBones.length]]}/End Site` };
      }
    });
  }
  let extent = 0;
  for (const v of ours.positions) extent = Math.max(extent, Math.abs(v));
  return { name, frames: ours.frameCount, points: ours.pointCount, maxDiff, worst, extent };
}

window.compareWithThree = compare;
document.body.dataset.ready = 'true';
