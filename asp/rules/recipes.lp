% Recipes: a host for every bracket; elements and assemblies follow (doc.lp).

#external _need(X) : bracket(X,_).
#external _part_ok(I) : component(I,_), manual.

% Each bracket is hosted by at most one of the components it joins ...
{ host(X,I) : joins(X,_,I,_) } 1 :- bracket(X,_).

% ... and by exactly one while its assumption holds (the explanation drops it).
hosted(X) :- host(X,_).
:- bracket(X,_), not hosted(X), _need(X).

% A component hosts the brackets at those of its attach points they hold.
hosted_at(I,A) :- host(X,I), joins(X,_,I,A).

% Every connection not to the bracket's host joins two elements: an assembly.
assembly(X,I,A,H) :- joins(X,_,I,A), host(X,H), I != H.

% Manual part creation: an element matches an allowed part when it hosts exactly the
% brackets at that part's attach points.
fits(I,P) :- manual, component(I,K), allowed_part(P,K),
             #count{ A : hosted_at(I,A), not allowed_host(P,A) } = 0,
             #count{ A : allowed_host(P,A), not hosted_at(I,A) } = 0.
matched(I) :- fits(I,_).
:- manual, component(I,_), not matched(I), _part_ok(I).

#show host/2.
