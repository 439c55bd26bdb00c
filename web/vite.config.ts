import { defineConfig, type Plugin } from 'vite';
import { viteSingleFile } from 'vite-plugin-singlefile';
import { readFileSync } from 'node:fs';
import { gzipSync } from 'node:zlib';
import { fileURLToPath } from 'node:url';

const wasmPath = fileURLToPath(new URL('../crate/wasm/pkg/swathplan_wasm_bg.wasm', import.meta.url));

/** `virtual:swathplan-wasm`: the wasm module gzipped and base64-encoded, so
 * the single HTML file carries it inline (about a third of the raw size) and
 * the worker inflates it with the browser's DecompressionStream — no fetch,
 * no network, works from file://. */
function inlineWasm(): Plugin {
  const id = 'virtual:swathplan-wasm';
  return {
    name: 'swathplan-inline-wasm',
    resolveId: (s) => (s === id ? '\0' + id : null),
    load(s) {
      if (s !== '\0' + id) return null;
      this.addWatchFile(wasmPath);
      const gz = gzipSync(readFileSync(wasmPath), { level: 9 });
      return `export default ${JSON.stringify(gz.toString('base64'))};`;
    },
  };
}

export default defineConfig({
  base: './',
  plugins: [inlineWasm(), viteSingleFile()],
  worker: { format: 'iife', plugins: () => [inlineWasm()] },
  build: {
    target: 'es2022',
    assetsInlineLimit: 1e8,
    chunkSizeWarningLimit: 1e5,
    outDir: 'dist',
    emptyOutDir: true,
    rollupOptions: { input: 'swathplan.html' },
  },
  server: { host: '127.0.0.1', open: '/swathplan.html' },
});
