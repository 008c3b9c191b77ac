// Bundles the replay page into ONE self-contained HTML file (JS and CSS inlined, no
// external resources), with a placeholder where a run's data JSON is embedded:
//
//   node viewer/build.mjs OUT.html
//
// python3 -m multilift.report then replaces the placeholder with the run's data.

import { build } from 'esbuild';
import { readFile, writeFile, mkdir } from 'node:fs/promises';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const out = process.argv[2];
if (!out) {
  console.error('usage: node viewer/build.mjs OUT.html');
  process.exit(2);
}

export const PLACEHOLDER = '__MULTILIFT' + '_DATA__';

const result = await build({
  entryPoints: [join(here, 'src', 'main.js')],
  bundle: true,
  minify: true,
  format: 'iife',
  target: ['es2020'],
  platform: 'browser',
  write: false,
  outdir: join(here, 'dist'),
  legalComments: 'eof',
  charset: 'utf8',
  logLevel: 'warning',
  define: { 'process.env.NODE_ENV': '"production"' },
});

let js = '';
let css = '';
for (const file of result.outputFiles) {
  if (file.path.endsWith('.js')) js += file.text;
  else if (file.path.endsWith('.css')) css += file.text;
}
if (!js) throw new Error('esbuild produced no JavaScript');

// Inline safely: nothing may close the surrounding element early.
js = js.replace(/<\/(script)/gi, '<\\/$1').replace(/<!--/g, '<\\!--');
css = css.replace(/<\/(style)/gi, '<\\/$1');

const template = await readFile(join(here, 'src', 'template.html'), 'utf8');
const pieces = template.split('<!--MULTILIFT_JS-->');
if (pieces.length !== 2 || !template.includes('<!--MULTILIFT_CSS-->')) {
  throw new Error('template.html must contain <!--MULTILIFT_CSS--> and <!--MULTILIFT_JS--> once each');
}
// split/join instead of String.replace: '$' in the bundle must stay literal.
const html = template
  .split('<!--MULTILIFT_CSS-->').join(`<style>\n${css}</style>`)
  .split('<!--MULTILIFT_JS-->').join(`<script>\n${js}</script>`);

const count = html.split(PLACEHOLDER).length - 1;
if (count !== 1) throw new Error(`the data placeholder must occur exactly once, found ${count}`);
const external = html.match(/\b(?:src|href)\s*=\s*["']?(?:https?:)?\/\//gi);
if (external) throw new Error(`the page must not load external resources: ${external.join(', ')}`);

await mkdir(dirname(resolve(out)), { recursive: true });
await writeFile(out, html);
console.log(`multilift: wrote ${out} (${(html.length / 1024).toFixed(0)} KiB)`);
