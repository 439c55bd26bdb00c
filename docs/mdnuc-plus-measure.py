#!/usr/bin/env python3
"""Measures mdnuc vs mdnuc+ (docs/mdnuc-plus.md): runs `swathplan plan` per
scene@resolution and variant, prints swath coverage, path length, turns
(heading changes > 45°, counted on plan.geojson) and aperture changes.

  cargo build --release -p swathplan
  python3 docs/mdnuc-plus-measure.py harbour@0.1 shaft@0.25 medes@0.1 ...
Env: SWATHPLAN (binary), WORK (scratch folder), DATA (../shared/data),
VARIANTS (space-separated subset), EXTRA (more plan arguments)."""
import json, math, subprocess, sys, os
S = os.environ.get("SWATHPLAN", "target/release/swathplan")
W = os.environ.get("WORK", "/tmp/mdnuc-plus")
D = os.environ.get("DATA", os.path.join(os.path.dirname(os.path.abspath(__file__)), "../../shared/data"))
def turns(geo):
    pts = []
    for f in geo["features"]:
        c = f["geometry"]["coordinates"]
        if pts and c and pts[-1] == c[0]:
            c = c[1:]
        pts += c
    if not pts: return 0
    lat0 = math.radians(pts[0][1])
    xy = [(p[0]*math.cos(lat0)*111320, p[1]*110540) for p in pts]
    n=0; prev=None
    for a,b in zip(xy, xy[1:]):
        dx,dy=b[0]-a[0],b[1]-a[1]
        if math.hypot(dx,dy)<1e-6: continue
        h=math.degrees(math.atan2(dx,dy))
        if prev is not None:
            d=(h-prev)%360; d=min(d,360-d)
            if d>45: n+=1
        prev=h
    return n
def run(name, args):
    out=f"{W}/out/{name}"
    os.makedirs(out, exist_ok=True)
    r=subprocess.run([S,"plan",*args,"--no-soundings","--format","geojson","--out",out,"-q","--json"],capture_output=True,text=True)
    if r.returncode: print(name, "FAILED", r.stderr.strip()); return
    d=json.loads(r.stdout)
    t=turns(json.load(open(out+"/plan.geojson")))
    print(f"{name:40s} cov {d['coverage_pct']:7.3f}%  path {d['path_length_m']:9.0f} m  turns {t:6d}  ap_changes {d['aperture_changes']:4d}  faces {d['mesh_faces']:7d}  plan {d['plan_ms']:.0f} ms", flush=True)
if __name__=="__main__":
    cases=sys.argv[1:]
    os.makedirs(W, exist_ok=True)
    for sc in ("saddle", "shaft", "harbour"):
        if not os.path.exists(f"{W}/{sc}.tif"):
            subprocess.run([S, "scene", sc, "--out", f"{W}/{sc}.tif", "--roi-out", f"{W}/{sc}_roi.geojson"], check=True, capture_output=True)
    base={"saddle":["--dem",f"{W}/saddle.tif","--roi",f"{W}/saddle_roi.geojson","--bands","4"],
          "shaft":["--dem",f"{W}/shaft.tif","--roi",f"{W}/shaft_roi.geojson","--depth-breaks","17.5"],
          "harbour":["--dem",f"{W}/harbour.tif","--roi",f"{W}/harbour_roi.geojson","--depth-breaks","15"],
          "medes":["--dem",f"{D}/medes_islands_10m/medes_islands_10m_elev.tif","--roi",f"{D}/medes_islands_10m/roi_cove_wgs84.geojson","--beams","256","--depth-breaks","15"]}
    variants={"mdnuc":["--planner","mdnuc"],"mdnuc+":["--planner","mdnuc+"],
              "mdnuc+leg":["--planner","mdnuc+","--aperture-per","leg"],
              "mdnuc+comb":["--planner","mdnuc+","--tree","comb"],
              "mdnuc+comb+leg":["--planner","mdnuc+","--tree","comb","--aperture-per","leg"],
              "mdnuc-comb":["--planner","mdnuc","--tree","comb"],
              "mdnuc-leg":["--planner","mdnuc","--aperture-per","leg"]}
    extra=os.environ.get("EXTRA","").split()
    vs=os.environ.get("VARIANTS","mdnuc mdnuc+ mdnuc+leg mdnuc+comb mdnuc+comb+leg").split()
    for c in cases:
        scene,res=c.split("@")
        for v in vs:
            run(f"{scene}@{res}/{v}", base[scene]+["--resolution",res]+variants[v]+extra)
