% One recipe per strategy: a recipe must be lexicographically least in its orbit
% under the automorphisms given (lex-leader symmetry breaking; predicates in doc.lp).

% The host of bracket position I, as a component index.
val(I,V) :- pos(I,X), host(X,C), cidx(C,V).

% Position I of the image under automorphism S: the image of the host read from J.
img(S,I,W) :- sym(S), perm_b(S,I,J), pos(J,X), host(X,C), perm_c(S,C,D), cidx(D,W).

% The recipe and its image agree on positions 1..I.
eqp(S,0) :- sym(S).
eqp(S,I) :- eqp(S,I-1), val(I,V), img(S,I,V).

% At the first position where they differ, the recipe must be the smaller.
:- eqp(S,I-1), val(I,V), img(S,I,W), V > W.
