# Summary line of one probe folder (reach train --seeds): means over the seeds of the three
# times, timeouts, cup hits, the objective J of docs/calibration.md, the Fig. 8 inversion
# leads and the Fig. 7 spread at A = 0.1.  usage: summarize.py DIR "sets" wall_s rc
import json, sys, os, glob, math
d, sets, wall, rc = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
P = {'before':1.79, 'after_3_contacts':1.40, 'trained':0.47}
rows=[]
for sd in sorted(glob.glob(d+'/seed-*'), key=lambda p:int(p.split('-')[-1])):
    try: e=json.load(open(sd+'/eval.json'))['conditions']
    except Exception: continue
    r={k:e[k]['mean_time_s'] for k in P}
    r['hits']=e['trained']['cup_hits']; r['valid']=e['trained']['valid_postures']
    r['seed']=int(sd.split('-')[-1])
    try:
        f8=json.load(open(sd+'/fig8_lead.json'))
        r['ls']=f8.get('inversion_lead_shoulder_s'); r['le']=f8.get('inversion_lead_elbow_s')
    except Exception: r['ls']=r['le']=None
    try:
        f7=[l.split(',') for l in open(sd+'/fig7_spread.csv').read().split()[1:]]
        r['f7']=float(f7[0][2])
    except Exception: r['f7']=float('nan')
    to = {k: sum(1 for t in e[k]['trials'] if t.get('valid',True) and t['cycles']>=600 and not t['reached']) for k in P}
    r['to_b']=to['before']; r['to_a']=to['after_3_contacts']
    rows.append(r)
if not rows:
    print(f"{os.path.basename(d)} | {sets} | FAILED rc={rc}"); sys.exit()
n=len(rows)
m={k:sum(r[k] for r in rows)/n for k in list(P)+['hits','valid','to_b','to_a']}
hf=m['hits']/m['valid']
J=((m['before']-1.79)/1.79)**2+((m['after_3_contacts']-1.40)/1.40)**2+((m['trained']-0.47)/0.47)**2+((hf-13/64)/(13/64))**2
J/=4
below=sum(1 for r in rows if r['after_3_contacts']<r['before'])
pos=sum(1 for r in rows if (r['ls'] or 0)>0 and (r['le'] or 0)>0)
lsm=[r['ls'] for r in rows if r['ls'] is not None]; lem=[r['le'] for r in rows if r['le'] is not None]
f8=f"lead s {sum(lsm)/max(len(lsm),1):.3f}/e {sum(lem)/max(len(lem),1):.3f} both>0 in {pos}/{n}"
f7=sum(r['f7'] for r in rows)/n
per=' '.join(f"s{r['seed']}:{r['before']:.2f}/{r['after_3_contacts']:.2f}/{r['trained']:.2f}/{r['hits']}" for r in rows)
print(f"{os.path.basename(d)} | {sets} | n={n} | before {m['before']:.2f} (to {m['to_b']:.1f}) | after3 {m['after_3_contacts']:.2f} (to {m['to_a']:.1f}, below in {below}/{n}) | trained {m['trained']:.3f} | hits {m['hits']:.1f}/{m['valid']:.0f} | J {J:.3f} | {f8} | fig7 {f7*100:.1f} cm | wall {wall}s | {per}")
