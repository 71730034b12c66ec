// Bundles the report's viewer (src/viewer.js + three.js) into one minified script for
// `binfuse report` to inline. Usage: node build.mjs <output.js>
import { build } from 'esbuild';

const out = process.argv[2] || 'dist/report_viewer.js';
await build({
  entryPoints: ['src/viewer.js'],
  bundle: true,
  minify: true,
  format: 'iife',
  target: ['es2020'],
  legalComments: 'eof',
  outfile: out,
  logLevel: 'warning',
});
console.log(`web: bundled the report viewer -> ${out}`);
