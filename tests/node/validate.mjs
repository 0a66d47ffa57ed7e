// Validates glTF files with the Khronos glTF-Validator: `node validate.mjs FILE|DIR…`.
// Prints each file's counts and every message; exits 1 when any file has an error or a warning
// (infos and hints are printed, not failures), 2 when no file was given or found.
import fs from 'node:fs';
import path from 'node:path';
import {gltfFiles} from './gltf_files.mjs';
import validator from 'gltf-validator';


const list = gltfFiles(process.argv.slice(2));
if (list.length === 0) {
  console.error('validate.mjs: no .glb or .gltf files given');
  process.exit(2);
}
let bad = 0;
for (const file of list) {
  const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
    uri: path.basename(file),
    maxIssues: 0,
    externalResourceFunction: (uri) =>
      Promise.reject(new Error(`external resource ${uri} (talkinghead writes none)`)),
  });
  const i = report.issues;
  console.log(
      `${path.basename(file)}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ` +
      `${i.numHints} hints (validator ${report.validatorVersion}; ` +
      `${report.info ? report.info.totalVertexCount + ' vertices, ' + report.info.animationCount + ' animations' : ''})`);
  for (const m of i.messages)
    console.log(`  [${['error', 'warning', 'info', 'hint'][m.severity]}] ${m.code} ${m.pointer || ''}: ${m.message}`);
  if (i.numErrors > 0 || i.numWarnings > 0) bad++;
}
console.log(`${list.length} files validated, ${bad} with errors or warnings`);
process.exit(bad ? 1 : 0);
