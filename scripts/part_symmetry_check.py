#!/usr/bin/python3
"""How far a part model moves under turns about its coordinate axes (a study behind the symmetry
metadata, docs/evaluation.md, issue 13; not the protocol: tests/sim/parts_test.cpp checks the labels).

Samples 6,000 points on the binary STL twice (area-weighted, seed 1) and prints, per axis and turn
(180, 120, 90, 60, 45, 30, 17, 7 degrees), the mean / max distance from the turned samples to the
other sample set; the first line gives the same for no turn (the sampling level).

    /usr/bin/python3 scripts/part_symmetry_check.py <data>/Object_models Eye_bolt DIN_connector
"""
import sys

import numpy as np


def stl(path):
    raw=open(path,"rb").read(); n=int(np.frombuffer(raw,dtype="<u4",count=1,offset=80)[0])
    tri=np.frombuffer(raw,dtype=np.dtype([("n","<f4",3),("v","<f4",(3,3)),("a","<u2")]),count=n,offset=84)
    return tri["v"].astype(np.float64)
def sample(T,k,rng):
    a=np.linalg.norm(np.cross(T[:,1]-T[:,0],T[:,2]-T[:,0]),axis=1)/2
    i=rng.choice(len(T),size=k,p=a/a.sum()); u=rng.random((k,1)); v=rng.random((k,1)); m=(u+v)>1; u[m]=1-u[m]; v[m]=1-v[m]
    return T[i,0]+u*(T[i,1]-T[i,0])+v*(T[i,2]-T[i,0])
def nn(A,B):
    out=np.empty(len(A))
    for s in range(0,len(A),500):
        d=((A[s:s+500,None,:]-B[None,:,:])**2).sum(-1); out[s:s+500]=np.sqrt(d.min(1))
    return out
def rot(axis,a):
    c,s=np.cos(a),np.sin(a); R=np.eye(3); i,j=[(1,2),(2,0),(0,1)][axis]; R[i,i]=c;R[i,j]=-s;R[j,i]=s;R[j,j]=c; return R
rng=np.random.default_rng(1)
for part in sys.argv[2:]:
    T=stl(f"{sys.argv[1]}/{part}.stl"); P=sample(T,6000,rng); Q=sample(T,6000,rng)
    V=T.reshape(-1,3); d=np.max(np.linalg.norm(V[:,None]-V[None,::50],axis=2)) if len(V)<20000 else float('nan')
    base=nn(P,Q)
    print(part, "centre", np.round(V.mean(0),2), "extent", np.round(V.max(0)-V.min(0),1), "sampling mean/max %.3f %.3f"%(base.mean(),base.max()))
    for axis in range(3):
        row=[]
        for deg in [180,120,90,60,45,30,17,7]:
            e=nn(P@rot(axis,np.radians(deg)).T,Q); row.append("%d:%.2f/%.2f"%(deg,e.mean(),e.max()))
        print("  axis","xyz"[axis]," ".join(row))
