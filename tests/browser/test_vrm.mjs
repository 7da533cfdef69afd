// Writes a small VRM 1.0 model for the viewer's tests: a glTF binary (GLB) with one node per
// bone of the daemon's skeleton, placed at its rest offset (T-pose, no rotations), one skinned
// mesh of a box per bone weighted fully to that bone, and the VRMC_vrm extension naming the
// humanoid bones. Built from GET /api/skeleton, so it fits whatever the daemon serves.

// bones: [{name, parent (index, -1 or null, or a parent's name), rest: [x, y, z]}], parents first.
export function make_test_vrm(bones) {
  const index = new Map(bones.map((b, i) => [b.name, i]));
  const parent_of = (b) => (typeof b.parent === 'number' ? b.parent : b.parent == null ? -1 : index.get(b.parent));
  const world = [];
  for (const b of bones) {
    const p = parent_of(b);
    world.push(p >= 0 ? world[p].map((v, k) => v + b.rest[k]) : [...b.rest]);
  }

  // A box per bone from its joint towards its first child (or a small cube on a leaf).
  const positions = [], normals = [], joints = [], weights = [], indices = [];
  bones.forEach((b, j) => {
    const child = bones.findIndex((c) => parent_of(c) === j);
    const a = world[j];
    const e = child >= 0 ? world[child] : a.map((v, k) => v + (k === 1 ? 0.06 : 0));
    const lo = a.map((v, k) => Math.min(v, e[k]) - 0.03), hi = a.map((v, k) => Math.max(v, e[k]) + 0.03);
    for (let axis = 0; axis < 3; ++axis) {
      for (const side of [0, 1]) {
        const u = (axis + 1) % 3, v = (axis + 2) % 3;
        const quad = [[0, 0], [1, 0], [1, 1], [0, 1]].map(([su, sv]) => {
          const p = [0, 0, 0];
          p[axis] = side ? hi[axis] : lo[axis];
          p[u] = su ? hi[u] : lo[u];
          p[v] = sv ? hi[v] : lo[v];
          return p;
        });
        const n = [0, 0, 0];
        n[axis] = side ? 1 : -1;
        // counter-clockwise seen from outside: (p1 - p0) x (p2 - p0) along the outward normal
        const d1 = quad[1].map((x, k) => x - quad[0][k]), d2 = quad[2].map((x, k) => x - quad[0][k]);
        const cross = [d1[1] * d2[2] - d1[2] * d2[1], d1[2] * d2[0] - d1[0] * d2[2], d1[0] * d2[1] - d1[1] * d2[0]];
        if (cross[axis] * n[axis] < 0) quad.reverse();
        const base = positions.length / 3;
        for (const p of quad) {
          positions.push(...p);
          normals.push(...n);
          joints.push(j, 0, 0, 0);
          weights.push(1, 0, 0, 0);
        }
        indices.push(base, base + 1, base + 2, base, base + 2, base + 3);
      }
    }
  });
  const inverse_binds = world.flatMap(([x, y, z]) => [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -x, -y, -z, 1]);

  // One binary buffer, a view per attribute.
  const chunks = [], views = [], accessors = [];
  let offset = 0;
  const add = (typed, accessor, target) => {
    const bytes = Buffer.from(typed.buffer, typed.byteOffset, typed.byteLength);
    views.push({ buffer: 0, byteOffset: offset, byteLength: bytes.length, ...(target ? { target } : {}) });
    chunks.push(bytes, Buffer.alloc((4 - (bytes.length % 4)) % 4));
    offset += bytes.length + ((4 - (bytes.length % 4)) % 4);
    accessors.push({ bufferView: views.length - 1, ...accessor });
    return accessors.length - 1;
  };
  const count = positions.length / 3;
  const min = [0, 1, 2].map((k) => Math.min(...positions.filter((_, i) => i % 3 === k)));
  const max = [0, 1, 2].map((k) => Math.max(...positions.filter((_, i) => i % 3 === k)));
  const attributes = {
    POSITION: add(new Float32Array(positions), { componentType: 5126, count, type: 'VEC3', min, max }, 34962),
    NORMAL: add(new Float32Array(normals), { componentType: 5126, count, type: 'VEC3' }, 34962),
    JOINTS_0: add(new Uint16Array(joints), { componentType: 5123, count, type: 'VEC4' }, 34962),
    WEIGHTS_0: add(new Float32Array(weights), { componentType: 5126, count, type: 'VEC4' }, 34962),
  };
  const indices_accessor = add(new Uint16Array(indices), { componentType: 5123, count: indices.length, type: 'SCALAR' }, 34963);
  const ibm = add(new Float32Array(inverse_binds), { componentType: 5126, count: bones.length, type: 'MAT4' });

  const nodes = bones.map((b, i) => {
    const kids = bones.map((c, k) => (parent_of(c) === i ? k : -1)).filter((k) => k >= 0);
    return { name: b.name, translation: b.rest, ...(kids.length ? { children: kids } : {}) };
  });
  const mesh_node = nodes.length;
  nodes.push({ name: 'body', mesh: 0, skin: 0 });
  const roots = bones.map((b, i) => (parent_of(b) < 0 ? i : -1)).filter((i) => i >= 0);
  const gltf = {
    asset: { version: '2.0', generator: 'marionette tests' },
    extensionsUsed: ['VRMC_vrm'],
    scene: 0,
    scenes: [{ nodes: [...roots, mesh_node] }],
    nodes,
    meshes: [{ primitives: [{ attributes, indices: indices_accessor, material: 0 }] }],
    materials: [{ name: 'robot', pbrMetallicRoughness: { baseColorFactor: [0.1, 0.7, 0.15, 1], metallicFactor: 0, roughnessFactor: 0.6 } }],
    skins: [{ joints: bones.map((_, i) => i), inverseBindMatrices: ibm, skeleton: roots[0] }],
    accessors,
    bufferViews: views,
    buffers: [{ byteLength: offset }],
    extensions: {
      VRMC_vrm: {
        specVersion: '1.0',
        meta: { name: 'test robot', version: '1', authors: ['Marionette'], licenseUrl: 'https://vrm.dev/licenses/1.0/',
          avatarPermission: 'everyone', commercialUsage: 'corporation', allowRedistribution: true, modification: 'allowModificationRedistribution' },
        humanoid: { humanBones: Object.fromEntries(bones.map((b, i) => [b.name, { node: i }])) },
      },
    },
  };

  let json = Buffer.from(JSON.stringify(gltf));
  json = Buffer.concat([json, Buffer.alloc((4 - (json.length % 4)) % 4, 0x20)]);
  const bin = Buffer.concat(chunks);
  const header = Buffer.alloc(12);
  header.writeUInt32LE(0x46546c67, 0);  // 'glTF'
  header.writeUInt32LE(2, 4);
  header.writeUInt32LE(12 + 8 + json.length + 8 + bin.length, 8);
  const chunk = (type, data) => {
    const h = Buffer.alloc(8);
    h.writeUInt32LE(data.length, 0);
    h.writeUInt32LE(type, 4);
    return Buffer.concat([h, data]);
  };
  return Buffer.concat([header, chunk(0x4e4f534a, json), chunk(0x004e4942, bin)]);
}
