// A procedural humanoid built from the daemon's skeleton message: one Object3D per bone placed at
// its rest offset (T-pose, identity local rotations), with a capsule from each bone to each of
// its children and a sphere or box on the leaves (head, hands, toes). Poses set the bones' local
// rotations and the root's position. Main thread only (owns three.js objects).
import * as THREE from 'three';

const radius_of = (name) => {
  if (/UpperLeg/.test(name)) return 0.065;
  if (/LowerLeg/.test(name)) return 0.05;
  if (/UpperArm/.test(name)) return 0.045;
  if (/LowerArm/.test(name)) return 0.038;
  if (/Foot/.test(name)) return 0.04;
  if (name === 'hips') return 0.08;
  if (name === 'spine' || name === 'chest') return 0.1;
  if (name === 'neck') return 0.04;
  return 0.04;
};

export class avatar {
  // cheap: Lambert shading and fewer segments (software rendering)
  constructor(scene, { cheap = false } = {}) {
    this.scene_ = scene;
    this.root_ = null;
    this.bones = new Map();
    this.visible_ = true;
    this.cheap_ = null;
    this.spec_ = null;  // the bones last built
    this.set_cheap(cheap);
  }

  // Switched in place by the viewer's adaptive quality: in software rendering the vertices cost
  // frame time too, so the body is built again with the other segment count.
  set_cheap(cheap) {
    if (cheap === this.cheap_) return;
    this.cheap_ = cheap;
    this.segments_ = cheap ? 8 : 14;
    for (const m of [this.material_, this.joint_material_, this.highlight_material_]) if (m) m.dispose();
    const material = (color) => (cheap ? new THREE.MeshLambertMaterial({ color }) : new THREE.MeshStandardMaterial({ color, roughness: 0.55 }));
    this.material_ = material(0x6f8fc9);
    this.joint_material_ = material(0xd9dee8);
    this.highlight_material_ = material(0xe0803a);
    if (this.spec_) this.build(this.spec_);
  }

  // bones: [{name, parent (index, -1, name or null), rest: [x, y, z]}], parents first.
  build(bones) {
    this.spec_ = bones;
    if (this.root_) {
      this.scene_.remove(this.root_);
      this.root_.traverse((o) => o.geometry && o.geometry.dispose());
    }
    this.bones.clear();
    this.root_ = new THREE.Group();
    this.root_.name = 'avatar';
    this.root_.visible = this.visible_;
    const parent_name = (b) => (typeof b.parent === 'number' ? (b.parent >= 0 ? bones[b.parent].name : null) : b.parent);
    const children = new Map();
    for (const b of bones) {
      const node = new THREE.Object3D();
      node.name = b.name;
      node.position.fromArray(b.rest);
      node.userData.rest = new THREE.Vector3().fromArray(b.rest);
      this.bones.set(b.name, node);
      const p = parent_name(b);
      (p && this.bones.has(p) ? this.bones.get(p) : this.root_).add(node);
      if (p) {
        if (!children.has(p)) children.set(p, []);
        children.get(p).push(b);
      }
    }
    const up = new THREE.Vector3(0, 1, 0);
    for (const b of bones) {
      const node = this.bones.get(b.name);
      const kids = children.get(b.name) || [];
      const joint = new THREE.Mesh(new THREE.SphereGeometry(radius_of(b.name) * 1.05, this.segments_, this.segments_ / 2 + 2), this.joint_material_);
      joint.castShadow = true;
      node.add(joint);
      for (const c of kids) {
        const offset = new THREE.Vector3().fromArray(c.rest);
        const length = offset.length();
        if (length < 1e-3) continue;
        const r = radius_of(b.name);
        const capsule = new THREE.Mesh(new THREE.CapsuleGeometry(r, Math.max(length - 2 * r, 0.01), this.segments_ / 2, this.segments_), this.material_);
        capsule.position.copy(offset).multiplyScalar(0.5);
        capsule.quaternion.setFromUnitVectors(up, offset.clone().normalize());
        capsule.castShadow = true;
        capsule.userData.bone = b.name;
        node.add(capsule);
      }
      if (!kids.length) this.add_leaf_(b, node);
    }
    this.scene_.add(this.root_);
  }

  add_leaf_(b, node) {
    let mesh;
    const along = new THREE.Vector3().fromArray(b.rest).normalize();
    if (b.name === 'head') {
      mesh = new THREE.Mesh(new THREE.SphereGeometry(0.11, this.segments_ + 8, this.segments_), this.material_);
      mesh.position.set(0, 0.1, 0.01);
    } else if (/Hand/.test(b.name)) {
      mesh = new THREE.Mesh(new THREE.BoxGeometry(0.14, 0.03, 0.08), this.material_);
      mesh.position.copy(along).multiplyScalar(0.07);
    } else {
      mesh = new THREE.Mesh(new THREE.BoxGeometry(0.08, 0.04, 0.08), this.material_);
      mesh.position.set(0, 0.0, 0.03);
    }
    mesh.castShadow = true;
    node.add(mesh);
  }

  // Hidden while the user's own avatar stands in for it; poses still apply, so it is ready again.
  set_visible(visible) {
    this.visible_ = visible;
    if (this.root_) this.root_.visible = visible;
  }

  // frame: {q: {bone: THREE.Quaternion}, root: THREE.Vector3 | null}
  apply(frame) {
    for (const [name, q] of Object.entries(frame.q)) {
      const node = this.bones.get(name);
      if (node) node.quaternion.copy(q);
    }
    const hips = this.root_ && this.root_.children[0];
    if (frame.root && hips) hips.position.copy(frame.root);
  }

  // Colours the bones of a mapping's joints for a moment (when its gesture is recognized).
  highlight(bone_names) {
    const set = new Set(bone_names);
    for (const [name, node] of this.bones)
      for (const child of node.children)
        if (child.userData.bone) child.material = set.has(name) ? this.highlight_material_ : this.material_;
  }
}
