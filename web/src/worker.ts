// The Web Worker that owns the wasm core, so the map never freezes while
// planning. Messages: { id, cmd, args } in; { id, type: 'progress' |
// 'result' | 'error', … } out. Cancelling is done by the page terminating
// this worker (a synchronous wasm call cannot read messages while it runs;
// the core's progress-callback cancellation is what the Node tests use).
import gzBase64 from 'virtual:swathplan-wasm';
import { initSync, plan, compare, loadRaster, exportPlan, planners, formats, defaults, capabilities, proj4Def } from '../../crate/wasm/pkg/swathplan_wasm.js';
import type { Commands, Request } from './api';

async function wasmBytes(): Promise<ArrayBuffer> {
  const bin = Uint8Array.from(atob(gzBase64), (c) => c.charCodeAt(0));
  const stream = new Blob([bin]).stream().pipeThrough(new DecompressionStream('gzip'));
  return new Response(stream).arrayBuffer();
}

const ready = wasmBytes().then((b) => initSync({ module: b }));

function progress(id: number) {
  return (stage: string, fraction: number) => {
    (self as any).postMessage({ id, type: 'progress', stage, fraction });
    return true;
  };
}

self.onmessage = async (ev: MessageEvent<Request>) => {
  const req = ev.data;
  const id = req.id;
  try {
    await ready;
    let result: Commands[typeof req.cmd][1];
    const transfer: Transferable[] = [];
    switch (req.cmd) {
      case 'info':
        result = { capabilities: capabilities(), planners: planners(), formats: formats(), defaults: defaults() };
        break;
      case 'loadRaster': {
        const r = loadRaster(req.args.dem, req.args.options);
        r.proj4 = r.proj4 || proj4Def(r.epsg);
        transfer.push(r.depth.buffer);
        result = r;
        break;
      }
      case 'plan':
        result = plan(req.args.dem, req.args.roi ?? undefined, req.args.options, progress(id));
        break;
      case 'compare':
        result = compare(req.args.dem, req.args.roi ?? undefined, req.args.options, progress(id));
        break;
      case 'export': {
        const bytes = exportPlan(req.args.format);
        transfer.push(bytes.buffer);
        result = bytes;
        break;
      }
      default:
        throw new Error(`unknown command ${(req as { cmd: string }).cmd}`);
    }
    (self as any).postMessage({ id, type: 'result', result }, transfer);
  } catch (e: any) {
    (self as any).postMessage({ id, type: 'error', message: e?.message ?? String(e) });
  }
};
