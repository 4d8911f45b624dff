#!/usr/bin/env python3
# Test-only: the search over designed case-1 regions of the Ch. 6 map (engine/tests/ch6.rs,
# ALT_MAPS / ALT_SEARCH). A design is 1-4 rotated Gaussians (x km, y km, sigma along km,
# sigma across km, rotation deg) that replace g1a-g1d in all five specs/ch6-case*.mission (the
# source flies its five cases on one map of 17 threats: fillers far from every track keep 17).
# Each design is flown with `sortie run`: first cases 1, 5 and 2 (a gate: claim 13's loss
# window, claim 14's permanent loss, claim 22 in case 5, fr within 5 %), then the rest --
# Tables 6.1-6.3 at the source's full columns, r_p 10 km (claim 19), psi* 60 deg (claim 20's
# loss), cases 3 and 4 -- scored on claims 13, 14, 17, 19, 20, 22, cases 3-5 not lost at the
# end, case 4 within r_s of its stopped target (ok4; the last climb only), and the tables'
# monotone pairs. A hill-climb from a start design; one JSON line per
# design on stdout.
#
# TE=SECONDS (the search of engine/tests/ch6.rs TE_SEARCH, claims 15 and 16): every spec flown
# with that estimation period (not given in Ch. 6); the design's last tuple is case 4's threat
# g3 (moved with the others: cases 3-5 fly round it); no gate; claims 15 (cases 3 and 5 at Vmin
# and inside r_p > 80 % of the time after the target slows) and 16 (case 4 at Vmin > 80 %,
# within [0.5, 1] fr > 50 %) scored as ch6.rs does; claim 13's window, claim 22's ratios and the
# shares of 15 and 16 shaped continuously. With TE, SAT=1 also scores Table 6.3 (claim 21: its
# monotone pairs and the saturation at fr 0.01) as a claim.
# With TE, COHERENT=1 (the last climb of TE_SEARCH, claim 13 first) adds moves of the whole
# case-1 region: g1a-g1c translated together along and across case 1's track near the loss
# (direction U), or stretched about their centroid along and across it (sigmas scaled with the
# spacing), besides the per-threat perturbations; a design is then scored with claim 13's flag
# and window first (score13) and the other claims' flags next; with SAT=1 as well, Table 6.3's
# pairs and saturation first instead (score21).
# Without TE the specs fly as they are (T_e 9 s and TE_SEARCH's g3 since that search); the
# searches of ALT_SEARCH ran on the map and period before it (ch6.rs ALT_G3, ALT_T_E).
#
#   S=$CARGO_TARGET_DIR/debug/sortie TH=2 SCALE=1 tests/regressions/ch6_map_search.py SEED 'PTS' N
import sys, re, math, json, os, random
from searchlib import flown, pool, spec, trajectory
SPEC={c:spec(f"ch6-case{c}") for c in range(1,6)}
TE=os.environ.get("TE")
if TE:
    SPEC={c:re.sub(r"  estimation period \S+ s\n",f"  estimation period {TE} s\n",t) for c,t in SPEC.items()}
    assert all(f"  estimation period {TE} s\n" in t for t in SPEC.values())
FROM={"ch6-case3":345.0,"ch6-case4":661.0,"ch6-case5":661.0}
FILL=['    threat g9 gaussian {\n      mean (50 km, 45 km)\n      sigma (4 km, 3 km)\n    }\n',
      '    threat g10 gaussian {\n      mean (-30 km, 50 km)\n      sigma (3 km, 4 km)\n    }\n',
      '    threat g11 gaussian {\n      mean (45 km, 45 km)\n      sigma (3 km, 3 km)\n    }\n',
      '    threat g12 gaussian {\n      mean (-50 km, 40 km)\n      sigma (3 km, 3 km)\n    }\n']
def block(name,a,b,sl,ss,rot):
    s=f"    threat {name} gaussian {{\n      mean ({a} km, {b} km)\n      sigma ({sl} km, {ss} km)\n"
    if rot: s+=f"      rotation {rot} deg\n"
    return s+"    }\n"
def g1text(pts):
    return "".join(block(f"g1{'abcd'[i]}",*p) for i,p in enumerate(pts))
def newmap(txt, pts):
    if TE:
        pts,g3=pts[:-1],block("g3",*pts[-1])
        txt,k=re.subn(r"    threat g3 gaussian \{\n.*?\n    \}\n",lambda m:g3,txt,count=1,flags=re.S)
        assert k==1
    # Drop the spec's g1 threats and fillers, put the design at the first one's place.
    blk=re.compile(r"    threat (g1[a-d]|g9|g10|g11|g12) gaussian \{\n.*?\n    \}\n", re.S)
    first=blk.search(txt).start()
    t=blk.sub("",txt)
    t=t[:first]+g1text(pts)+t[first:]
    t=t.replace("    zone nfz-north", "".join(FILL[:4-len(pts)])+"    zone nfz-north",1)
    assert t.count("gaussian {")==17
    return t
def run(txt):
    with flown(txt) as r:
        if r is None: return None
        j=json.loads(r[0]); h=trajectory(r[1],"hawk")["samples"]; c=trajectory(r[1],"convoy")["samples"]
    v=j["vehicles"][0]
    rs=float(re.search(r"sensor range (\S+) km",txt).group(1))*1000
    fr=float(re.search(r"fr (\S+) /km",txt).group(1))
    lost=[];cur=None;fmax=0;tf=0;w661=0
    t0=FROM.get(re.search(r'mission "([^"]+)"',txt).group(1),0.0)
    vmin=float(re.search(r"speed (\S+) km/h \.\.",txt).group(1))/3.6
    rp=float(re.search(r"proximity (\S+) km",txt).group(1))*1000
    na=nv=ni=nc=0
    for a,b in zip(h,c):
        t=float(a["t_s"]); dd=math.hypot(float(a["x_m"])-float(b["x_m"]),float(a["y_m"])-float(b["y_m"]))
        if t>=t0:
            na+=1; nv+=abs(float(a["speed_mps"])-vmin)<0.5; ni+=dd<=rp; nc+=0.5<=float(a["ptem_per_km2"])/fr<=1.0
        if t>=661: w661=max(w661,dd)
        if dd>rs:
            if cur is None: cur=[t,t,0.0]
            cur[1]=t; cur[2]=max(cur[2],float(b["ptem_per_km2"])/fr)
        elif cur: lost.append(cur); cur=None
        fmax=max(fmax,float(a["ptem_per_km2"])/fr)
    end=False
    if cur: lost.append(cur); end=True
    return dict(vmin=nv/na,inside=ni/na,near=nc/na,w661=w661,rs=rs,tel=v["exposure"],ttel=v["target_exposure"],L=v["length_m"]/1e3,lost=lost,end=end,fmax=fmax)
RP=[0.5,3,5,7.5,8]; HD=[45,30,15,10,5]; FR=[0.0028,0.005,0.0075,0.01,0.02]
def jobs_of(pts):
    b=newmap(SPEC[1],pts); J={}
    for rp in RP: J[("rp",rp)]=b.replace("proximity 7.5 km",f"proximity {rp} km")
    for h in HD: J[("hd",h)]=b.replace("hdc 45 deg",f"hdc {h} deg")
    for fr in FR: J[("fr",fr)]=b.replace("fr 0.0028 /km",f"fr {fr} /km")
    J[("rp",10)]=b.replace("proximity 7.5 km","proximity 10 km")
    J[("hd",60)]=b.replace("hdc 45 deg","hdc 60 deg")
    for c in (2,3,4,5): J[("c",c)]=newmap(SPEC[c],pts)
    return J
def evaluate(pts, ex):
    J=jobs_of(pts)
    g=dict(zip([("c",1),("c",5),("c",2)], ex.map(run,[J[("rp",7.5)],J[("c",5)],J[("c",2)]])))
    if any(v is None for v in g.values()): return -1,{}
    c1=g[("c",1)]; L=c1["lost"]; c5=g[("c",5)]; c2=g[("c",2)]
    ok13= len(L)==1 and not c1["end"] and 150<=L[0][0]<=210 and 210<=L[0][1]<=270 and L[0][2]>=1
    ok14= c2["end"] and c2["lost"][-1][2]>=1
    ratio5=c5["tel"]/max(c5["ttel"],1e-9)
    gate= ok13 and ok14 and ratio5<0.5 and not c5["end"] and all(v["fmax"]<1.05 for v in g.values())
    gate= gate or bool(TE)
    if not gate:
        return 10*ok13+8*ok14-min(ratio5,3)*5, dict(full=False,gate=False,ok13=ok13,ok14=ok14,ratio5=round(ratio5,3),lost1=L,c5=(round(c5["tel"],4),round(c5["ttel"],4)))
    keys=[k for k in J if not (k[0] in("rp","hd","fr") and k[1] in (7.5,45,0.0028)) and k not in (("c",5),("c",2))]
    r=dict(zip(keys, ex.map(run, [J[k] for k in keys])))
    r.update(g); r[("rp",7.5)]=g[("c",1)]
    r[("hd",45)]=r[("fr",0.0028)]=r[("rp",7.5)]; r[("c",1)]=r[("rp",7.5)]
    if any(v is None for v in r.values()): return -1,{}
    c1=r[("c",1)]; L=c1["lost"]
    ok13= len(L)==1 and not c1["end"] and 150<=L[0][0]<=210 and 210<=L[0][1]<=270 and L[0][2]>=1
    c2=r[("c",2)]; ok14= c2["end"] and c2["lost"][-1][2]>=1
    ok17= all(r[("c",i)]["fmax"]<1.05 for i in range(1,6))
    ok19= len(r[("rp",10)]["lost"])>0
    ok20b= r[("hd",60)]["end"]
    ok22= [r[("c",i)]["tel"]<0.5*r[("c",i)]["ttel"] for i in range(1,6)]
    ok35= not any(r[("c",i)]["end"] for i in (3,4,5))
    ok4= r[("c",4)]["w661"]<r[("c",4)]["rs"]
    ok15= all(r[("c",i)]["vmin"]>0.8 and r[("c",i)]["inside"]>0.8 for i in (3,5))
    ok16= r[("c",4)]["vmin"]>0.8 and r[("c",4)]["near"]>0.5
    m=lambda a,sgn: sum(1 for i in range(len(a)-1) if sgn*(a[i+1]-a[i])>0)
    t61=[r[("rp",x)]["tel"] for x in RP]; l61=[r[("rp",x)]["L"] for x in RP]
    t62=[r[("hd",x)]["tel"] for x in HD]; l62=[r[("hd",x)]["L"] for x in HD]
    t63=[r[("fr",x)]["tel"] for x in FR]; l63=[r[("fr",x)]["L"] for x in FR]
    s61=m(t61,-1)+m(l61,-1)                     # max 8
    s62=m(t62,+1)+ (max(l62)-min(l62)<0.05*l62[0])  # max 5
    sat= abs(t63[4]-t63[3])<=1e-3*t63[3] and abs(l63[4]-l63[3])<0.01
    s63=m(t63[:4],+1)+m(l63[:4],-1)+2*sat       # max 8
    sc=100+5*ok4+10*ok13+8*ok14+5*ok17+3*ok19+3*ok20b+4*sum(ok22)+5*ok35+s61+2*s62+2*s63
    if TE:
        # Claim 13's window (one loss, starting in [150, 210] s, ending in [210, 270] s), claim
        # 22's ratios and the shares of claims 15 and 16, shaped.
        d13= (abs(L[0][0]-195)+abs(L[0][1]-240))/30 if L else 10
        d13+= 3*(len(L)!=1) + 3*c1["end"]
        r22= sum(max(0,r[("c",i)]["tel"]/max(r[("c",i)]["ttel"],1e-9)-0.45) for i in range(1,6))
        s1516= sum(min(r[("c",i)][k],0.85) for i in (3,5) for k in ("vmin","inside"))+min(r[("c",4)]["vmin"],0.85)+min(r[("c",4)]["near"],0.55)
        sc+= 8*ok15+8*ok16+4*s1516-min(d13,10)-3*min(r22,3)
        if os.environ.get("SAT")=="1":
            # Table 6.3 scored as a claim (21): its pairs and the saturation at 0.01, shaped by
            # the unconstrained (fr 0.02) flight's largest f against 0.01.
            sc+= 8*(s63==8) - 5*max(0.0, r[("fr",0.02)]["fmax"]*0.02-0.01)/0.01
    full= (ok15 and ok16 or not TE) and ok4 and ok13 and ok14 and ok17 and ok19 and ok20b and all(ok22) and ok35 and s61==8 and s62==5 and s63==8
    return sc, dict(full=full,gate=True,ok15=ok15,ok16=ok16,s15=[[round(r[("c",i)][k],2) for k in ("vmin","inside","near")] for i in (3,4,5)],ok4=ok4,ok13=ok13,ok14=ok14,ok17=ok17,ok19=ok19,ok20b=ok20b,ok22=ok22,ok35=ok35,s61=s61,s62=s62,s63=s63,sat=sat,
        lost1=L,c22=[(round(r[("c",i)]["tel"],4),round(r[("c",i)]["ttel"],4)) for i in range(1,6)],
        t61=[round(x,4) for x in t61],l61=[round(x,2) for x in l61],t62=[round(x,4) for x in t62],l62=[round(x,2) for x in l62],t63=[round(x,4) for x in t63],l63=[round(x,2) for x in l63])
U=(-0.13,0.99)  # case 1's target track direction over ~200-300 s (the law (6.20)-(6.21))
def held(i):
    # The flags of claims 14-20 and 22 (Tables 6.1 and 6.2 at their full pairs), cases 3-5
    # kept, case 4 within r_s: what a focused score keeps.
    return i["ok14"]+i["ok15"]+i["ok16"]+i["ok17"]+i["ok19"]+i["ok20b"]+all(i["ok22"])+i["ok35"]+i["ok4"]+(i["s61"]==8)+(i["s62"]==5)
def score13(sc,i):
    if not i: return sc
    L=i["lost1"]
    d13=(abs(L[0][0]-195)+abs(L[0][1]-240))/30 if L else 10
    return 20*i["ok13"]-3*min(d13,10)+6*held(i)+0.2*sc
def score21(sc,i):
    if not i: return sc
    return 20*(i["s63"]==8)+6*held(i)+2*i["s63"]+0.2*sc
def coherent(pts,rng):
    g,g3=pts[:-1],pts[-1]
    k=rng.random()
    if k<0.3:
        d=rng.gauss(0,1.5); e=rng.gauss(0,1.0)
        g=[(round(a+d*U[0]+e*U[1],2),round(b+d*U[1]-e*U[0],2),sl,ss,r) for a,b,sl,ss,r in g]
    elif k<0.55:
        cx=sum(p[0] for p in g)/len(g); cy=sum(p[1] for p in g)/len(g)
        f=math.exp(rng.gauss(0,0.12)); c=math.exp(rng.gauss(0,0.12)); out=[]
        for a,b,sl,ss,r in g:
            dx,dy=a-cx,b-cy; al=(dx*U[0]+dy*U[1])*f; ac=(dx*U[1]-dy*U[0])*c
            out.append((round(cx+al*U[0]+ac*U[1],2),round(cy+al*U[1]-ac*U[0],2),round(max(1.0,sl*math.sqrt(f*c)),2),round(max(1.0,ss*math.sqrt(f*c)),2),r))
        g=out
    else:
        return perturb(pts,rng,0.5 if rng.random()<0.7 else 1.0)
    return g+[g3]
def perturb(pts,rng,scale):
    out=[]
    for a,b,sl,ss,rot in pts:
        out.append((round(a+rng.gauss(0,1)*scale,2),round(b+rng.gauss(0,1)*scale,2),round(max(1.0,sl*math.exp(rng.gauss(0,0.08)*scale)),2),round(max(1.0,ss*math.exp(rng.gauss(0,0.08)*scale)),2),round(rot+rng.gauss(0,3)*scale,1)))
    return out
if __name__=="__main__":
    rng=random.Random(int(sys.argv[1])); pts=[tuple(p) for p in json.loads(sys.argv[2])]; N=int(sys.argv[3])
    CO=bool(TE) and os.environ.get("COHERENT")=="1"
    focus=score21 if os.environ.get("SAT")=="1" else score13
    with pool() as ex:
        bs,bi=evaluate(pts,ex)
        if CO: bs=focus(bs,bi)
        print(json.dumps(dict(i=0,sc=bs,pts=pts,**bi)),flush=True)
        for i in range(1,N+1):
            SC=float(os.environ.get("SCALE","1"))
            nd=coherent(pts,rng) if CO else perturb(pts,rng,SC*(0.5 if i%3 else 1.0))
            sc,info=evaluate(nd,ex)
            if CO: sc=focus(sc,info)
            print(json.dumps(dict(i=i,sc=sc,pts=nd,**info)),flush=True)
            if sc>=bs: pts,bs=nd,sc
