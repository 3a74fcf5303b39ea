// glb_colors.mjs GLB: loads the file with three.js's GLTFLoader (web/node_modules, as the viewer
// page does) and prints one line per instance: its InstancedMesh's name, the instance's position
// and its instanceColor ("none" for a mesh without one). test_color compares them with our gains.
// GLB.materials.txt gets the type of every InstancedMesh's material (MeshBasicMaterial for an unlit one).
import { readFileSync, writeFileSync } from 'fs';
import { dirname, join } from 'path';
import { fileURLToPath } from 'url';

const web = join(dirname(fileURLToPath(import.meta.url)), '..', 'web', 'node_modules', 'three');
const THREE = await import(join(web, 'build', 'three.module.js'));
const { GLTFLoader } = await import(join(web, 'examples', 'jsm', 'loaders', 'GLTFLoader.js'));
const buf = readFileSync(process.argv[2]);
const data = buf.buffer.slice(buf.byteOffset, buf.byteOffset + buf.byteLength);
const gltf = await new Promise((ok, fail) => new GLTFLoader().parse(data, '', ok, fail));
const m = new THREE.Matrix4(), p = new THREE.Vector3(), lines = [], types = new Set();
gltf.scene.traverse((o) => {
  if (!o.isInstancedMesh) return;
  types.add(o.material.type);
  for (let i = 0; i < o.count; i++) {
    o.getMatrixAt(i, m);
    p.setFromMatrixPosition(m);
    const c = o.instanceColor ? Array.from(o.instanceColor.array.slice(3 * i, 3 * i + 3)).join(' ') : 'none';
    lines.push(`${o.name} ${p.x} ${p.y} ${p.z} ${c}`);
  }
});
console.log(lines.join('\n'));
writeFileSync(process.argv[2] + '.materials.txt', [...types].join('\n') + '\n');
