// Plays every translation track of a glTF file with three.js (GLTFLoader,
// then an AnimationMixer driving the loaded scene, CUBICSPLINE included) and prints one JSON
// line per file: {file, tracks: [{name, interpolation, times, values}]},
// where `times` are N evenly spaced sample times over the track's range and
// `values` the played positions (x, y, z per sample). With PLAY=quaternion
// in the environment, the rotation tracks instead (x, y, z, w per sample).
//
// Usage: [PLAY=quaternion] node play.mjs N FILE...
import { readFile } from "node:fs/promises";
import path from "node:path";
import { pathToFileURL } from "node:url";
import { AnimationMixer, LoopOnce, PropertyBinding } from "three";
import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";

// GLTFLoader reports fetch progress with a browser event type.
globalThis.ProgressEvent ??= class ProgressEvent extends Event {
  constructor(type, init = {}) {
    super(type);
    Object.assign(this, init);
  }
};

const interpolationName = (track) => {
  const mode = track.getInterpolation();
  if (track.createInterpolant?.isInterpolantFactoryMethodGLTFCubicSpline) return "CUBICSPLINE";
  return { 2300: "STEP", 2301: "LINEAR", 2302: "SMOOTH" }[mode] ?? String(mode);
};

async function play(file, n) {
  let bytes = await readFile(file);
  if (bytes[0] === 0x7b) {
    // Node's fetch cannot read file: URLs, so external buffers of a .gltf
    // are inlined as data URIs first (relative to the file's folder).
    const doc = JSON.parse(bytes.toString("utf8"));
    for (const b of doc.buffers ?? []) {
      if (b.uri && !b.uri.startsWith("data:")) {
        const data = await readFile(path.join(path.dirname(file), decodeURIComponent(b.uri)));
        b.uri = "data:application/octet-stream;base64," + data.toString("base64");
      }
    }
    bytes = Buffer.from(JSON.stringify(doc));
  }
  const ab = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  const base = pathToFileURL(path.dirname(path.resolve(file)) + "/").href;
  const gltf = await new Promise((resolve, reject) => new GLTFLoader().parse(ab, base, resolve, reject));
  // Play each clip as an application does: an AnimationMixer on the
  // loaded scene, the clip's action played once and held at its end, the
  // mixer set to each sample time, the node's position read back.
  const tracks = [];
  for (const clip of gltf.animations) {
    const mixer = new AnimationMixer(gltf.scene);
    const action = mixer.clipAction(clip);
    action.setLoop(LoopOnce, 1);
    action.clampWhenFinished = true;
    action.play();
    for (const track of clip.tracks) {
      if (!track.name.endsWith("." + property)) continue;
      const { nodeName } = PropertyBinding.parseTrackName(track.name);
      const node = PropertyBinding.findNode(gltf.scene, nodeName);
      const t0 = track.times[0];
      const t1 = track.times[track.times.length - 1];
      const times = [];
      const values = [];
      for (let i = 0; i < n; i++) {
        const t = n === 1 ? t0 : t0 + ((t1 - t0) * i) / (n - 1);
        mixer.setTime(t);
        times.push(t);
        const v = node[property];
        values.push(v.x, v.y, v.z);
        if (property === "quaternion") values.push(v.w);
      }
      tracks.push({ name: track.name, interpolation: interpolationName(track), times, values });
    }
    mixer.stopAllAction();
  }
  return { file, tracks };
}

const property = process.env.PLAY === "quaternion" ? "quaternion" : "position";
const [n, ...files] = process.argv.slice(2);
for (const file of files) {
  process.stdout.write(JSON.stringify(await play(file, Number(n))) + "\n");
}
