# Cup contacts before the reward in an evaluation: trials, steps per hit, how long before
# the reward the first touch comes, where on the cup.  usage: graze.py RUN/eval_trained.csv [cup_x cup_y]
import csv, sys, math, collections
path=sys.argv[1]; cx=float(sys.argv[2]) if len(sys.argv)>2 else 0.0; cy=float(sys.argv[3]) if len(sys.argv)>3 else 0.3
tr=collections.OrderedDict()
for r in csv.DictReader(open(path)):
    tr.setdefault(int(r['trial']),[]).append(r)
lead=[]; ang=[]; nsteps=[]; hit=0
for k,rows in tr.items():
    rew=[i for i,r in enumerate(rows) if r['reward']=='1']
    cups=[i for i,r in enumerate(rows) if r['cup_contact']=='1' and (not rew or i<rew[0])]
    if cups:
        hit+=1
        nsteps.append(len(cups))
        if rew: lead.append((rew[0]-cups[0])*0.01)
        r=rows[cups[0]]; x=float(r['fingertip_x'])-cx; y=float(r['fingertip_y'])-cy
        ang.append(math.degrees(math.atan2(y,x)))
def q(v):
    v=sorted(v); n=len(v)
    return f"median {v[n//2]:.2f}, range {v[0]:.2f}..{v[-1]:.2f}" if v else "-"
print(f"{path}: {hit} of {len(tr)} trials touch the cup before the handle; cup steps per hit {q(nsteps)}; first cup touch precedes the reward by {q(lead)} s; fingertip angle about the cup axis at the first touch {q(ang)} deg")
