#!/usr/bin/env python3
# The solver-effort sweep of README "Solver effort" (issue #12): every shipped scenario x PGS
# iterations x pre-roll (x stabilisation iterations), settle = 0, through target/release/loadshare
# (every assets/scenarios/*.toml).
#   python3 tools/sweep_solver_effort.py [PGS,..] [PRE_ROLL,..] [STAB,..]   (REPS=3, OUT=sweep.json,
#   LOADSHARE_BIN=target/release/loadshare, SCENARIOS=a,b to sweep only those)
import json, re, subprocess, sys, os, itertools
import pathlib; root=str(pathlib.Path(__file__).resolve().parent.parent)
scen=sorted(f[:-5] for f in os.listdir(f'{root}/assets/scenarios') if f.endswith('.toml') and not f.startswith('_'))
if os.environ.get('SCENARIOS'): scen=[s for s in scen if s in os.environ['SCENARIOS'].split(',')]
pgs=[int(x) for x in sys.argv[1].split(',')] if len(sys.argv)>1 else [1,2,4,8]
pre=[float(x) for x in sys.argv[2].split(',')] if len(sys.argv)>2 else [0.0,0.1]
stab=[int(x) for x in sys.argv[3].split(',')] if len(sys.argv)>3 else [1]
reps=int(os.environ.get('REPS','3'))
rows=[]
for s in scen:
    src=open(f'{root}/assets/scenarios/{s}.toml').read()
    for p,r,st in itertools.product(pgs,pre,stab):
        txt=re.sub(r'^(settle|pgs_iterations|pre_roll|stabilization_iterations) = .*\n', '', src, flags=re.M)
        txt=txt.replace('[simulation]\n', f'[simulation]\npgs_iterations = {p}\npre_roll = {r}\nstabilization_iterations = {st}\n',1)
        f=f'{root}/assets/scenarios/_sweep_{s}.toml'
        open(f,'w').write(txt)
        best=None
        for _ in range(reps):
            out=subprocess.run([os.environ.get('LOADSHARE_BIN',f'{root}/target/release/loadshare'),'run',f,'--json'],capture_output=True,text=True)
            j=json.loads(out.stdout)
            if j['ticks']==0: break
            us=j['wall_time_s']/max(j['ticks'],1)*1e6
            if best is None or us<best[0]: best=(us,j)
        os.remove(f)
        if best is None: best=(0.0,j)
        us,j=best
        rows.append(dict(scenario=s,pgs=p,pre_roll=r,stab=st,status=j['status'],ticks=j['ticks'],tick_us=us,
            pos_um=j['max_position_error_m']*1e6, grip=j['max_grip_wrench_error_rel']*100,
            first=j['first_tick_grip_wrench_error_rel']*100, fint=j['max_internal_measured']['euclidean']['force_n'],
            solver_us=j['solver_ns_median']/1e3, rtf=j['realtime_factor']))
        r_=rows[-1]
        print(f"{s:18} pgs {p} stab {st} pre {r:4} {r_['status']:10} tick {us:6.1f} us  pos {r_['pos_um']:7.2f} um  grip {r_['grip']:6.3f} %  first {r_['first']:7.3f} %  Fint {r_['fint']:.4f} N  solver {r_['solver_us']:.1f} us", flush=True)
json.dump(rows,open(os.environ.get('OUT','sweep.json'),'w'),indent=1)
