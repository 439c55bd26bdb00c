// The Web Worker that owns the wasm core, so the map never freezes while
// planning. Messages: { id, cmd, args } in; { id, type: 'progress' |
// 'result' | 'error', … } out. Cancelling is done by the page terminating
// this worker (a synchronous wasm call cannot read messages while it runs;
// the core's progress-callback cancellation is what the Node tests use).
import gzBase64 from 'virtual:swathplan-wasm';
import { initSync, plan, compare, loadRaster, exportPlan, planners, formats, defaults, proj4Def } from '../../crate/wasm/pkg/swathplan_wasm.js';

async function wasmBytes(): Promise<ArrayBuffer> {
  const bin = Uint8Array.from(atob(gzBase64), (c) => c.charCodeAt(0));
  const stream = new Blob([bin]).stream().pipeThrough(new DecompressionStream('gzip'));
  return new Response(stream).arrayBuffer();
}

const ready = wasmBytes().then((b) => initSync({ module: b }));

type Msg = { id: number; cmd: string; args: any };

function progress(id: number) {
  return (stage: string, fraction: number) => {
    (self as any).postMessage({ id, type: 'progress', stage, fraction });
    return true;
  };
}

self.onmessage = async (ev: MessageEvent<Msg>) => {
  const { id, cmd, args } = ev.data;
  try {
    await ready;
    let result: any;
    const transfer: Transferable[] = [];
    switch (cmd) {
      case 'info':
        result = { planners: planners(), formats: formats(), defaults: defaults() };
        break;
      case 'loadRaster':
        result = loadRaster(args.dem, args.options);
        result.proj4 = result.proj4 || proj4Def(result.epsg);
        transfer.push(result.depth.buffer);
        break;
      case 'plan':
        result = plan(args.dem, args.roi ?? undefined, args.options, progress(id));
        break;
      case 'compare':
        result = compare(args.dem, args.roi ?? undefined, args.options, progress(id));
        break;
      case 'export':
        result = exportPlan(args.format);
        transfer.push(result.buffer);
        break;
      default:
        throw new Error(`unknown command ${cmd}`);
    }
    (self as any).postMessage({ id, type: 'result', result }, transfer);
  } catch (e: any) {
    (self as any).postMessage({ id, type: 'error', message: e?.message ?? String(e) });
  }
};
