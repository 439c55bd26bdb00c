// The last session (raster bytes, ROI, no-go areas, settings, start point) in IndexedDB,
// so a reload on the quay loses nothing.
import type { SwathPlanOptions } from './api';

const DB = 'swathplan', STORE = 'session', KEY = 'last';

export type Session = {
  demName?: string; dem?: Uint8Array; prj?: string;
  roiGeoJson?: string; roiName?: string;
  /** No-go areas as the core receives them: { name, text } (GeoJSON, WGS 84). */
  avoid?: { name: string; text: string }[];
  options?: SwathPlanOptions; start?: [number, number] | null;
};

function open(): Promise<IDBDatabase> {
  return new Promise((resolve, reject) => {
    const r = indexedDB.open(DB, 1);
    r.onupgradeneeded = () => r.result.createObjectStore(STORE);
    r.onsuccess = () => resolve(r.result);
    r.onerror = () => reject(r.error);
  });
}

export async function loadSession(): Promise<Session> {
  try {
    const db = await open();
    return await new Promise((resolve) => {
      const g = db.transaction(STORE).objectStore(STORE).get(KEY);
      g.onsuccess = () => resolve((g.result as Session) ?? {});
      g.onerror = () => resolve({});
    });
  } catch {
    return {};
  }
}

export async function saveSession(patch: Session): Promise<void> {
  try {
    const cur = await loadSession();
    const db = await open();
    await new Promise<void>((resolve) => {
      const t = db.transaction(STORE, 'readwrite');
      t.objectStore(STORE).put({ ...cur, ...patch }, KEY);
      t.oncomplete = () => resolve();
      t.onerror = () => resolve();
    });
  } catch {
    /* private mode without IndexedDB: the session is simply not kept */
  }
}
