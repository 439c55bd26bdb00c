// The worker's commands, typed from the wasm package's own .d.ts (made by
// wasm-bindgen from crate/wasm), so the page and the worker agree with the
// core on every option and result key.
import type {
  Capabilities, CompareResult, PlanResult, RasterInfo, SwathPlanOptions,
} from '../../crate/wasm/pkg/swathplan_wasm.js';

export type {
  AvoidSummary, Capabilities, CompareResult, CoverageGrid, PlanResult, RasterInfo, SafetySummary, Summary, SwathPlanOptions,
} from '../../crate/wasm/pkg/swathplan_wasm.js';

/** What the page learns at start: the core's capabilities and the option defaults. */
export type Info = { capabilities: Capabilities; planners: string[]; formats: string[]; defaults: SwathPlanOptions };

/** Command name → [arguments, result]. */
export type Commands = {
  info: [Record<string, never>, Info];
  loadRaster: [{ dem: Uint8Array; options: SwathPlanOptions }, RasterInfo];
  plan: [{ dem: Uint8Array; roi?: string; options: SwathPlanOptions }, PlanResult];
  compare: [{ dem: Uint8Array; roi?: string; options: SwathPlanOptions }, CompareResult];
  export: [{ format: string }, Uint8Array];
};
export type Command = keyof Commands;
export type Request = { [C in Command]: { id: number; cmd: C; args: Commands[C][0] } }[Command];
