%*
coassembly's ASP contract: every input and output predicate of the rule files.
All names (instances, kinds, brackets, slots, attach points) are strings; counts and
labels are integers. The Python side produces the inputs in asp/facts.py and reads the
outputs in asp/design.py and asp/recipes.py; user rule files (--rules) may use every
predicate listed here.
*%

% ======================================================================== design.lp

%*! instance(I,K)
Structural component instance I is of structural kind K.
Input. *%

%*! config(C,K,R)
Configuration C of kind K is taken by exactly R instances (its recurrence).
Input. *%

%*! config_ap(C,A,B,S)
In configuration C, attach point A takes slot S of a bracket of type B.
Input. *%

%*! slot(B,S,N)
Slot S of bracket type B holds exactly N connections.
Input. *%

%*! label(B,G)
G (1..n) labels one of the n anonymous brackets of type B that the object uses.
Input. *%

%*! dorder(B,N,I,A)
The N-th place in a fixed order of the attach points (I,A) that may take a bracket
of type B; brackets are labelled by first appearance in this order.
Input. *%

%*! fixed_config(I,C)
Without a layout, identical instances are interchangeable: instance I is given
configuration C (the loader deals configurations out in order).
Input. *%

%*! member_next(I,J,A)
Without a layout: I and J are consecutive interchangeable instances (same kind and
configuration) and A is their first attach point.
Input. *%

%*! layout
The task has a layout: only attach points that lie near each other share a bracket.
Input. *%

%*! near(I1,A1,I2,A2)
In the layout, attach point A1 of I1 and A2 of I2 lie within the tolerance (both orders).
Input. *%

%*! uses(I,C)
Instance I takes configuration C.
Output. *%

%*! at(I,A,B,G)
Attach point A of instance I is held by bracket G of type B.
Output. *%

% ======================================================================== recipes.lp

%*! component(I,K)
Structural component I of kind K in the design.
Input. *%

%*! bracket(X,B)
Bracket instance X of type B in the design (content-derived names such as "T1").
Input. *%

%*! joins(X,S,I,A)
Slot S of bracket X holds attach point A of component I: one connection.
Input. *%

%*! manual
Part creation is manual: every element must match an allowed part.
Input. *%

%*! allowed_part(P,K)
Allowed part P has a body of kind K (manual mode).
Input. *%

%*! allowed_host(P,A)
Allowed part P hosts the brackets at its attach point A, and no others (manual mode).
Input. *%

%*! host(X,I)
Bracket X is hosted by component I: it is part of I's element.
Output. *%

%*! assembly(X,I,A,H)
The connection of bracket X to attach point A of component I is an assembly: it joins
element I to element H, the host of X.
Output. *%

%*! hosted_at(I,A)
Component I hosts the bracket at its attach point A.
Output (derived). *%

%*! _need(X) , _part_ok(I) , _rule(K)
Assumptions used to explain a task without recipes: bracket X must have a host,
component I must match an allowed part, user rule K is enforced. Internal.
Input (externals). *%

% ======================================================================== distinct.lp

%*! pos(I,X)
Bracket X is position I of the recipe vector (design order).
Input. *%

%*! cidx(C,N)
Component C has index N (design order): the values of the recipe vector.
Input. *%

%*! sym(S)
S names a non-identity automorphism used for symmetry breaking.
Input. *%

%*! perm_b(S,I,J)
Under automorphism S, position I of the image reads the host at position J.
Input. *%

%*! perm_c(S,C,D)
Automorphism S maps component C to D.
Input. *%

%*! val(I,V) , img(S,I,W) , eqp(S,I)
The recipe vector, its image under S, and "equal up to position I". Internal.
Output (derived). *%
