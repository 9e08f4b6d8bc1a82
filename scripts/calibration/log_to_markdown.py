# probes.log (probe.sh) as the markdown table of docs/calibration.md.  usage: log_to_markdown.py probes.log
import sys
# convert probes.log lines to markdown rows
print("| probe | `--set` | seeds | before (timeouts) | after 3 (timeouts; below before) | trained | trained cup hits | J | Fig. 8 inversion leads s / e (both > 0) | Fig. 7 spread A=0.1 | per seed: before / after 3 / trained / hits |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
for l in open(sys.argv[1]):
    f=[x.strip() for x in l.split('|')]
    if len(f)<12:
        print(f"| {f[0]} | {f[1]} | failed | | | | | | | | |"); continue
    name,sets,n,bef,aft,tr,hits,J,lead,f7,wall,per=f[:12]
    sets=' '.join(sets.split()) or '(none: the defaults)'
    n=n.replace('n=','')
    bef=bef.replace('before ','').replace('(to ','(')
    aft=aft.replace('after3 ','').replace('(to ','(').replace('below in ','')
    tr=tr.replace('trained ','')
    hits=hits.replace('hits ','')
    J=J.replace('J ','')
    lead=lead.replace('lead s ','').replace('/e ',' / ').replace(' both>0 in ',' (')+')'
    f7=f7.replace('fig7 ','')
    per=per.replace('s','').replace(' ','; ')
    print(f"| {name} | `{sets}` | {n} | {bef} | {aft} | {tr} | {hits} | {J} | {lead} | {f7} | {per} |")
