"""Regenerates the configuration table in docs/config.md from the comments in pipeline.toml.

Run from the repository root after editing pipeline.toml: python3 tools/config_table.py
(tests/testsuite/config_doc.rs fails when the table and pipeline.toml disagree)."""
import re
table=''; rows=[]; comments={}
lines=open('pipeline.toml').read().splitlines()
i=0
while i < len(lines):
    s=lines[i].strip()
    code=s.split('#')[0].strip()
    if code.startswith('[') and '=' not in code:
        table=code.strip('[]'); i+=1; continue
    m=re.match(r'^([A-Za-z_0-9]+|"[^"]+")\s*=\s*(.*)$', s)
    if m:
        key,rest=m.groups(); key=key.strip('"')
        if rest.startswith('[') and not rest.split('#')[0].strip().endswith(']'):
            val='[…]'; c=rest.split('#',1)[1].strip() if '#' in rest else ''
            while not lines[i].strip().startswith(']'): i+=1
        elif rest.startswith('"'):
            q=rest.index('"',1); val=rest[:q+1]; tail=rest[q+1:]; c=tail.split('#',1)[1] if '#' in tail else ''
        else:
            val,c=(rest.split('#',1)+[''])[:2]
        val=val.strip(); c=c.strip().replace('|','\\|')
        rows.append((table+'.'+key,val,c))
    i+=1
out=['| key | default | meaning |','|---|---|---|']+[f'| `{k}` | `{v}` | {c} |' for k,v,c in rows]
r=open('docs/config.md').read()
a,b=r.split('<!-- config:start -->'); _,b=b.split('<!-- config:end -->')
open('docs/config.md','w').write(a+'<!-- config:start -->\n'+'\n'.join(out)+'\n<!-- config:end -->'+b)
