// A second, independent consumer: three.js's GLTFLoader and AnimationMixer in node.
// `node three_check.mjs FILE|DIR…`: for every file, loads it, checks that every name in each
// mesh's extras.targetNames is in every primitive's morphTargetDictionary at its own index, and,
// when the file has an animation, samples it with an AnimationMixer. When FILE.expected.json
// sits beside a file (written by test_gltf_export: {tolerance, frames:[{time, positions}]}), the
// posed vertices three.js computes (morphs + skinning, SkinnedMesh.applyBoneTransform) at those
// times must equal the CPU rig's positions within the tolerance. Exits 1 on any failure.
import fs from 'node:fs';
import path from 'node:path';
import {gltfFiles} from './gltf_files.mjs';
import * as THREE from 'three';
import {GLTFLoader} from 'three/examples/jsm/loaders/GLTFLoader.js';


// Node 20 lacks ProgressEvent, which three's FileLoader raises while fetching a data: URI buffer.
if (typeof globalThis.ProgressEvent === 'undefined')
  globalThis.ProgressEvent = class ProgressEvent extends Event {
    constructor(type, init = {}) { super(type); Object.assign(this, init); }
  };

// Node has no image decoder: textures become empty THREE.Textures (geometry is what we check).
class NoImages {
  constructor(parser) { this.name = 'talkinghead_no_images'; this.parser = parser; }
  loadTexture() { return Promise.resolve(new THREE.Texture()); }
}

function load(file) {
  const loader = new GLTFLoader();
  loader.register((parser) => new NoImages(parser));
  const bytes = fs.readFileSync(file);
  const data = /\.glb$/i.test(file) ? bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength)
                                    : bytes.toString('utf8');
  return new Promise((resolve, reject) => loader.parse(data, '', resolve, reject));
}

function posedPositions(root, out) {
  // Every mesh under root: morphs (relative targets) then skinning; keyed by _TH_VERTEX.
  root.updateMatrixWorld(true);
  root.traverse((obj) => {
    if (!obj.isMesh) return;
    const g = obj.geometry;
    const pos = g.attributes.position, src = g.attributes._th_vertex;
    if (!src) return;
    const morphs = g.morphAttributes.position || [];
    const infl = obj.morphTargetInfluences || [];
    if (obj.isSkinnedMesh) obj.skeleton.update();
    const v = new THREE.Vector3();
    for (let i = 0; i < pos.count; i++) {
      v.fromBufferAttribute(pos, i);
      for (let k = 0; k < morphs.length; k++)
        if (infl[k] !== 0) {
          v.x += infl[k] * morphs[k].getX(i);
          v.y += infl[k] * morphs[k].getY(i);
          v.z += infl[k] * morphs[k].getZ(i);
        }
      if (obj.isSkinnedMesh) obj.applyBoneTransform(i, v);
      v.applyMatrix4(obj.matrixWorld);
      out.set(src.getX(i), [v.x, v.y, v.z]);
    }
  });
}

let failures = 0;
const fail = (file, msg) => { console.log(`FAIL ${path.basename(file)}: ${msg}`); failures++; };
const list = gltfFiles(process.argv.slice(2));
if (list.length === 0) { console.error('three_check.mjs: no files'); process.exit(2); }
for (const file of list) {
  let gltf;
  try { gltf = await load(file); } catch (e) { fail(file, `GLTFLoader: ${e.message || e}`); continue; }
  const json = gltf.parser.json;
  let names = [], meshes = 0;
  gltf.scene.traverse((obj) => {
    if (!obj.isMesh) return;
    meshes++;
    const meshIndex = gltf.parser.associations.get(obj)?.meshes;
    const expected = json.meshes[meshIndex ?? 0].extras?.targetNames || [];
    names = expected;
    const dict = obj.morphTargetDictionary || {};
    expected.forEach((n, k) => { if (dict[n] !== k) fail(file, `${obj.name}: target ${n} at ${dict[n]}, expected ${k}`); });
    if (expected.length !== (obj.morphTargetInfluences || []).length)
      fail(file, `${obj.name}: ${(obj.morphTargetInfluences || []).length} influences for ${expected.length} names`);
  });
  let line = `${path.basename(file)}: ${meshes} primitives, ${names.length} targets all in morphTargetDictionary`;
  if (gltf.animations.length) {
    const clip = gltf.animations[0];
    const mixer = new THREE.AnimationMixer(gltf.scene);
    mixer.clipAction(clip).play();
    const fps = json.animations[0].extras?.fps || 25;
    const frames = Math.round(clip.duration * fps) + 1;
    let mesh = null;
    gltf.scene.traverse((o) => { if (o.isMesh && !mesh) mesh = o; });
    // Sample every frame: the largest weight and where (three.js's own interpolation).
    let peak = {w: 0, name: '', t: 0};
    const influenceMeshes = [];
    gltf.scene.traverse((o) => { if (o.isMesh) influenceMeshes.push(o); });
    for (let f = 0; f < frames; f++) {
      mixer.setTime(f / fps);
      const w = mesh.morphTargetInfluences;
      for (let k = 0; k < w.length; k++)
        if (Math.abs(w[k]) > Math.abs(peak.w)) peak = {w: w[k], name: names[k], t: f / fps};
      for (const o of influenceMeshes)
        for (let k = 0; k < w.length; k++)
          if (o.morphTargetInfluences[k] !== w[k]) fail(file, `primitive ${o.name} weight ${k} differs at t=${f / fps}`);
    }
    const sample = [`${frames} frames sampled, largest |weight| ${names.length ? peak.name + '=' + peak.w.toFixed(4) + ' at t=' + peak.t.toFixed(2) + 's' : '(no targets)'}`];
    line += `; animation "${clip.name}" ${clip.tracks.length} tracks, ${clip.duration.toFixed(2)} s; ${sample.join(', ')}`;
    const expFile = file.replace(/\.(glb|gltf)$/i, '.expected.json');
    if (fs.existsSync(expFile)) {
      const exp = JSON.parse(fs.readFileSync(expFile, 'utf8'));
      let worst = 0;
      for (const fr of exp.frames) {
        mixer.setTime(fr.time);
        const got = new Map();
        posedPositions(gltf.scene, got);
        if (got.size !== fr.positions.length) fail(file, `${got.size} vertices posed, ${fr.positions.length} expected`);
        for (const [v, p] of got) {
          const q = fr.positions[v];
          worst = Math.max(worst, Math.hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]));
        }
      }
      line += `; three.js posed vs rig at ${exp.frames.length} frames: worst ${worst.toExponential(2)} (tolerance ${exp.tolerance.toExponential(2)})`;
      if (!(worst <= exp.tolerance)) fail(file, `three.js posed vertices differ from the rig by ${worst}`);
    }
  }
  console.log(line);
}
console.log(`${list.length} files loaded by three.js r${THREE.REVISION}, ${failures} failures`);
process.exit(failures ? 1 : 0);
