// The glTF files named on a command line: each FILE as given, each DIR's *.glb and *.gltf in
// name order (shared by validate.mjs and three_check.mjs).
import fs from 'node:fs';
import path from 'node:path';

export function gltfFiles(args) {
  const out = [];
  for (const a of args) {
    if (fs.statSync(a).isDirectory()) {
      for (const f of fs.readdirSync(a).sort())
        if (/\.(glb|gltf)$/i.test(f)) out.push(path.join(a, f));
    } else {
      out.push(a);
    }
  }
  return out;
}
