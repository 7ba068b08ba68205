#!/usr/bin/python3
"""The table of docs/results/robots.md, "The default configuration": default, paper, robust and
reservoir on the streams of lowd_streams.py. Usage: lowd_table.py OGPOE_STREAM DIR [CONFIGS]
(CONFIGS: a comma list of the names below; default all)."""
import subprocess, json, statistics, sys
import os
if len(sys.argv) not in (3, 4): sys.exit('usage: lowd_table.py OGPOE_STREAM DIR [CONFIGS] (the streams of lowd_streams.py)')
S = sys.argv[1]
os.chdir(sys.argv[2])
fams={
 'sinc_sorted':  (['train_s0.csv','train_s1.csv','train_s2.csv','train_s3.csv','train_l0.csv','train_l1.csv','train_l2.csv','train_l3.csv'], 'test.csv', 1,10,20,20, 0.2),
 'sinc_shuffled':(['train_s0_shuf.csv','train_s1_shuf.csv','train_s2_shuf.csv','train_s3_shuf.csv','train_l0_shuf.csv','train_l1_shuf.csv','train_l2_shuf.csv','train_l3_shuf.csv'], 'test.csv', 1,10,20,20, 0.2),
 'ns1d': ([f'ns1d_{s}_train.csv' for s in range(6)], None, 1,10,20,20, 0.3),
 's2d':  ([f's2d_{s}_train.csv' for s in range(6)], None, 2,20,20,40, 0.7),
 's3d':  ([f's3d_{s}_train.csv' for s in range(6)], None, 3,20,50,40, 0.7),
}
cfgs={'default':['--config','default'], 'default-noglobal':['--config','default','--global','off'],
      'paper':['--config','paper'], 'robust':['--config','robust'], 'reservoir':['--config','reservoir']}
if len(sys.argv) == 4: cfgs={k:v for k,v in cfgs.items() if k in sys.argv[3].split(',')}
print('| stream | config | RMSE median | worst | K median | capacity hits | update p99 ms (max over streams) |')
print('|---|---|---|---|---|---|---|')
for fam,(trs,te,D,M,B,I,lam) in fams.items():
  for cn,ca in cfgs.items():
    rm=[];K=[];hits=0;p99=0
    for tr in trs:
      test = te or tr.replace('_train','_test')
      a=[S,'--train',tr,'--test',test,'--dim',str(D),'--M',str(M),'--batch',str(B),'--init',str(I),'--standardize','--quiet']+ca
      if cn=='paper': a+=['--lambda',str(lam)]
      r=subprocess.run(a,capture_output=True,text=True)
      if r.returncode: print(fam,cn,tr,r.stderr[-300:]); continue
      d=json.loads(r.stdout.strip().splitlines()[-1])
      rm.append(d['rmse'][0]);K.append(d['experts']);hits+=d['capacity_hits'];p99=max(p99,d['update_ms']['p99'])
    print(f'| {fam} | {cn} | {statistics.median(rm):.4f} | {max(rm):.4f} | {statistics.median(K):.0f} | {hits} | {p99:.1f} |')
    sys.stdout.flush()
