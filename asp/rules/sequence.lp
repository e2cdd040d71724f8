% Placement orders: hosts, an anchor and the order elements are put in place (sequence.py).
% Loaded after recipes.lp, whose host/2 and user rules it shares. Inputs:
%   steps(N)                    the number of elements;
%   unit(C,E)                   component C is placed as part of element E (a flat of
%                               several components, or C alone: E = C);
%   candidate(X,H)              H may host bracket X (the domains of the hosts);
%   anchor_ok(E)                E may be the anchor;
%   mating(I,E,O1,O2)           rule I: E may not move when O1 and O2 are both in place
%                               (O1 = O2: when O1 is in place) ...
%   mating_host(I,X,H)          ... while X is hosted by H, for every such fact of I,
%   mating_approach(I,D)        ... and while E moves along approach D;
%   cost(X,H,C), anchor_cost(X,H,C)  what hosting X on H costs (H built at a spot, or in
%                               place as the anchor), minimised;
%   cut(K,X,H)                  the hosts of cut K may not all hold.
% Output: host(X,H), at(E,T) (E is placed T-th; the anchor at 0), approach(E,D).

step(0..N-1) :- steps(N).
:- host(X,H), not candidate(X,H).
:- cut(K,_,_), host(X,H) : cut(K,X,H).

% Two elements are neighbours when a bracket on one of them joins the other.
neighbour(E,F) :- host(X,H), joins(X,_,C,_), unit(H,E), unit(C,F), E != F.
neighbour(F,E) :- neighbour(E,F).
element(E) :- unit(_,E).

% One element per step and one step per element; the first placed is the anchor.
1 { at(E,T) : step(T) } 1 :- element(E).
1 { at(E,T) : element(E) } 1 :- step(T).
:- at(E,0), not anchor_ok(E).
placed(E,T) :- at(E,T).
placed(E,T+1) :- placed(E,T), step(T+1).
before(O,E) :- at(E,T), placed(O,T-1).

% Every other element moves after at least one of its neighbours is in place.
follows(E) :- before(C,E), neighbour(E,C).
:- at(E,T), T > 0, not follows(E).

% An element whose rules name approaches moves along exactly one of them.
approach_option(E,D) :- mating(I,E,_,_), mating_approach(I,D).
1 { approach(E,D) : approach_option(E,D) } 1 :- approach_option(E,_).

% The mating rules of E hold while _mating(E) does (the explanation drops them).
#external _mating(E) : element(E).
:- mating(I,E,O1,O2), _mating(E), before(O1,E), before(O2,E),
   host(X,H) : mating_host(I,X,H); approach(E,D) : mating_approach(I,D).

#minimize { C,X : host(X,H), cost(X,H,C), unit(H,E), not at(E,0) ;
            C,X : host(X,H), anchor_cost(X,H,C), unit(H,E), at(E,0) }.

#show host/2.
#show at/2.
#show approach/2.
