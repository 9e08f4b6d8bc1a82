# Reached trials, cup-contact steps and the map cells (21 x 21) an evaluation visits.
# usage: evalstats.py RUN/eval_before.csv ...
import csv, sys, math, collections
def load(path):
    tr = collections.OrderedDict()
    for r in csv.DictReader(open(path)):
        tr.setdefault(int(r['trial']), []).append(r)
    return tr
def stats(path):
    tr = load(path)
    cells = set(); n=0; cup=0; steps=0; reached=0; T=[]; cupfirst=0; cuptrial=0
    per=[]
    for k, rows in tr.items():
        s0=float(rows[0]['start_shoulder_deg']); e0=float(rows[0]['start_elbow_deg'])
        rew = any(r['reward']=='1' for r in rows)
        c = sum(r['cup_contact']=='1' for r in rows)
        steps += len(rows)-1; cup += c
        tcells=set()
        for r in rows:
            s=math.degrees(float(r['shoulder'])); e=math.degrees(float(r['elbow']))
            cell=(round(s/9), round(e/8)); cells.add(cell); tcells.add(cell)
        reached += rew
        if c: cuptrial+=1
        per.append((s0,e0,rew,len(rows)-1,c,len(tcells)))
    print(f"{path}: {len(tr)} trials, reached {reached}, cup-contact steps {cup} of {steps} ({100*cup/max(steps,1):.0f} %), trials with cup contact {cuptrial}, 21x21 cells visited (all trials) {len(cells)}, mean cells per trial {sum(p[5] for p in per)/len(per):.1f}")
    return per
for p in sys.argv[1:]:
    per=stats(p)
