% Designs: which anonymous bracket holds which attach point (predicates in doc.lp).

% Each instance takes exactly one configuration of its kind.
1 { uses(I,C) : config(C,K,_) } 1 :- instance(I,K).

% A configuration is taken by exactly as many instances as its recurrence.
:- config(C,_,R), #count{ I : uses(I,C) } != R.

% Without a layout the loader has dealt the configurations out already.
:- fixed_config(I,C), not uses(I,C).

% An attach point of a taken configuration demands a slot of a bracket type.
demand(I,A,B,S) :- uses(I,C), config_ap(C,A,B,S).

% Each demand is held by exactly one of the brackets of its type.
1 { at(I,A,B,G) : label(B,G) } 1 :- demand(I,A,B,S).

% Every bracket's slot holds exactly its number of connections.
:- label(B,G), slot(B,S,N), #count{ I,A : at(I,A,B,G), demand(I,A,B,S) } != N.

% A bracket joins distinct components.
:- at(I,A1,B,G), at(I,A2,B,G), A1 < A2.

% Brackets are anonymous: label them by first appearance in the demand order, so each
% set of bracket groups has one labelling (value precedence).
pos(B,N,G) :- dorder(B,N,I,A), at(I,A,B,G).
seen(B,N,G) :- pos(B,N,G).
seen(B,N,G) :- seen(B,N-1,G), dorder(B,N,_,_).
:- pos(B,N,G), G > 1, not seen(B,N-1,G-1).

% Interchangeable instances are ordered by the bracket at their first attach point.
:- member_next(I,J,A), at(I,A,B,G1), at(J,A,B,G2), G1 > G2.

% With a layout, attach points that share a bracket lie near each other.
:- layout, at(I1,A1,B,G), at(I2,A2,B,G), (I1,A1) < (I2,A2), not near(I1,A1,I2,A2).

#show uses/2.
#show at/4.
