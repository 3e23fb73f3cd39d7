// Bundles the replay viewer (web/src/viewer.js and its imports, three.js and
// urdf-loader included) into one minified IIFE that the replay page inlines.
//
//   node web/build.mjs [--out FILE]      (default: web/dist/viewer.js)
//
// No network, no source map (the bundle is inlined into every replay.html,
// so its size is paid once per run folder).

import * as esbuild from 'esbuild';
import { readFile, mkdir } from 'node:fs/promises';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));

function parseArgs(argv) {
  let out = path.join(here, 'dist', 'viewer.js');
  for (let i = 0; i < argv.length; i++) {
    if (argv[i] === '--out' && argv[i + 1]) out = path.resolve(argv[++i]);
    else if (argv[i].startsWith('--out=')) out = path.resolve(argv[i].slice(6));
    else throw new Error(`unknown argument ${argv[i]} (usage: node build.mjs [--out FILE])`);
  }
  return { out };
}

// urdf-loader imports three's STL and COLLADA loaders for mesh geometry. The
// replay URDFs use primitives only (and the viewer installs its own mesh
// callback), so the loaders are replaced by a stub that keeps them, and about
// half of the bundle, out.
const meshLoaderStub = {
  name: 'hitrack-mesh-loader-stub',
  setup(build) {
    build.onResolve({ filter: /examples\/jsm\/loaders\/(STLLoader|ColladaLoader)\.js$/ }, (args) => ({
      path: path.basename(args.path, '.js'),
      namespace: 'hitrack-stub',
    }));
    build.onLoad({ filter: /.*/, namespace: 'hitrack-stub' }, (args) => ({
      contents: `export class ${args.path} {
        constructor() { throw new Error('${args.path}: mesh geometry is not supported by the replay viewer'); }
      }`,
      loader: 'js',
    }));
  },
};

const { out } = parseArgs(process.argv.slice(2));
await mkdir(path.dirname(out), { recursive: true });
const result = await esbuild.build({
  entryPoints: [path.join(here, 'src', 'viewer.js')],
  bundle: true,
  format: 'iife',
  minify: true,
  sourcemap: false,
  legalComments: 'none',
  target: ['chrome110', 'firefox110', 'safari16'],
  platform: 'browser',
  outfile: out,
  plugins: [meshLoaderStub],
  logLevel: 'warning',
});
if (result.errors.length) process.exit(1);

// The bundle goes verbatim into a <script> element: it must not contain what
// would end that element or switch the HTML parser's script states.
const code = await readFile(out, 'utf8');
for (const bad of ['</script', '<!--', '<script']) {
  if (code.toLowerCase().includes(bad)) {
    console.error(`build.mjs: the bundle contains "${bad}", which cannot be inlined in replay.html`);
    process.exit(1);
  }
}
console.log(`${path.relative(process.cwd(), out)}: ${(code.length / 1024).toFixed(1)} KiB`);
