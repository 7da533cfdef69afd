// The user's own avatar from a VRM file (0.x or 1.0, through @pixiv/three-vrm). The daemon's
// bones are VRM humanoid bones with a T-pose rest and identity local rotations, which is what
// three-vrm's "normalized" bones are, so a pose's rotations go onto them one to one. The root's
// motion is scaled by the ratio of the two hips heights, so a taller model steps as far in
// proportion. Main thread only (owns three.js objects).
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { VRMLoaderPlugin, VRMUtils } from '@pixiv/three-vrm';

export async function load_vrm(buffer, name) {
  const loader = new GLTFLoader();
  loader.register((parser) => new VRMLoaderPlugin(parser));
  const gltf = await loader.parseAsync(buffer, '');
  const vrm = gltf.userData.vrm;
  if (!vrm || !vrm.humanoid) throw new Error(`${name}: not a VRM file (no VRM humanoid in it)`);
  if (!vrm.humanoid.getNormalizedBoneNode('hips')) throw new Error(`${name}: the VRM has no hips bone`);
  VRMUtils.removeUnnecessaryVertices(gltf.scene);
  VRMUtils.combineSkeletons(gltf.scene);
  VRMUtils.rotateVRM0(vrm);  // VRM 0.x faces -Z; 1.0 and the daemon's skeleton face +Z
  vrm.scene.traverse((o) => { if (o.isMesh) { o.castShadow = true; o.frustumCulled = false; } });
  return new vrm_avatar(vrm, name);
}

export class vrm_avatar {
  constructor(vrm, name) {
    this.vrm = vrm;
    this.name = name;
    const hips = vrm.humanoid.getNormalizedBoneNode('hips');
    this.hips_ = hips;
    this.hips_rest_ = hips.position.clone();
    this.skeleton_hips_ = null;  // the daemon's rest hips position, from the skeleton message
    this.delta_ = new THREE.Vector3();
  }

  // Names of the daemon's bones that this model has.
  bones_found(names) {
    return names.filter((n) => this.vrm.humanoid.getNormalizedBoneNode(n));
  }

  set_skeleton(bones) {
    const hips = (bones || []).find((b) => b.name === 'hips');
    this.skeleton_hips_ = hips ? new THREE.Vector3().fromArray(hips.rest) : null;
  }

  // frame: {q: {bone: THREE.Quaternion}, root: THREE.Vector3 | null}, as for the built-in avatar.
  apply(frame) {
    for (const [name, q] of Object.entries(frame.q)) {
      const node = this.vrm.humanoid.getNormalizedBoneNode(name);
      if (node) node.quaternion.copy(q);
    }
    if (frame.root && this.skeleton_hips_ && this.skeleton_hips_.y > 0) {
      const scale = this.hips_rest_.y / this.skeleton_hips_.y;
      this.delta_.copy(frame.root).sub(this.skeleton_hips_).multiplyScalar(scale);
      this.hips_.position.copy(this.hips_rest_).add(this.delta_);
    }
  }

  // Copies the normalized bones onto the model's own bones (and runs spring bones).
  update(dt) {
    this.vrm.update(dt);
  }

  dispose(scene) {
    scene.remove(this.vrm.scene);
    VRMUtils.deepDispose(this.vrm.scene);
  }
}
