// `npm run build`: copies the browser files the viewer needs from node_modules into web/vendor/
// (the daemon serves only web/; nothing is fetched from a CDN), plus the demo's templates and
// mappings from data/demo/ so the page can seed an empty demo.
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const web = path.dirname(fileURLToPath(import.meta.url));
const root = path.dirname(web);
const vendor = path.join(web, 'vendor');
const copies = [
  ['node_modules/three/build/three.module.js', 'three/three.module.js'],
  ['node_modules/three/build/three.core.js', 'three/three.core.js'],
  ['node_modules/three/examples/jsm/controls/OrbitControls.js', 'three/addons/controls/OrbitControls.js'],
  ['node_modules/three/examples/jsm/loaders/GLTFLoader.js', 'three/addons/loaders/GLTFLoader.js'],
  ['node_modules/three/examples/jsm/loaders/BVHLoader.js', 'three/addons/loaders/BVHLoader.js'],
  ['node_modules/three/examples/jsm/utils/BufferGeometryUtils.js', 'three/addons/utils/BufferGeometryUtils.js'],
  ['node_modules/three/examples/jsm/utils/SkeletonUtils.js', 'three/addons/utils/SkeletonUtils.js'],
  ['node_modules/three/LICENSE', 'three/LICENSE'],
  ['node_modules/@pixiv/three-vrm/lib/three-vrm.module.js', 'three-vrm/three-vrm.module.js'],
  ['node_modules/@pixiv/three-vrm/LICENSE', 'three-vrm/LICENSE'],
  ['data/demo/templates.json', 'demo/templates.json'],
  ['data/demo/mappings.json', 'demo/mappings.json'],
];
fs.rmSync(vendor, { recursive: true, force: true });
for (const [from, to] of copies) {
  const dest = path.join(vendor, to);
  fs.mkdirSync(path.dirname(dest), { recursive: true });
  fs.copyFileSync(path.join(root, from), dest);
}
fs.writeFileSync(path.join(vendor, '.gitignore'), '*\n');
console.log(`web/vendor: ${copies.length} files`);
