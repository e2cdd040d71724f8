%*
coassembly's ASP contract: every input and output predicate of the rule files.
All names (instances, kinds, brackets, slots, attach points) are strings; counts and
labels are integers. The Python side produces the inputs (asp/design.py: design_facts, asp/recipes.py:
recipe_facts) and reads the outputs in asp/design.py and asp/recipes.py; user rule files (--rules) may use every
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

%*! demand(I,A,B,S) , pos(B,N,G) , seen(B,N,G)
Attach point A of instance I needs slot S of a bracket of type B; the N-th demand of
type B (dorder) goes to label G; label G appears by the N-th demand (value
precedence over labels). Internal.
Output (derived). *%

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

%*! hosted(X) , fits(I,P) , matched(I)
Bracket X has a host; in manual part mode component I with its brackets matches
allowed part P; I matches some part. Internal.
Output (derived). *%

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

% ======================================================================== sequence.lp

%*! steps(N)
There are N elements to place (a flat of several components counts once).
Input. *%

%*! unit(C,E)
Component C is placed as part of element E: its flat (named by its base), or C itself.
Input. *%

%*! candidate(X,H)
Component H may host bracket X (the domain of X's host).
Input. *%

%*! anchor_ok(E)
Element E may be the anchor (built in place, placed first).
Input. *%

%*! mating(I,E,O1,O2)
Mating rule I: element E may not move while O1 and O2 are both in place (O1 = O2:
while O1 is in place).
Input. *%

%*! mating_host(I,X,H)
Rule I applies only while bracket X is hosted by H (every such fact of I).
Input. *%

%*! mating_approach(I,D)
Rule I applies only while E moves along approach D (a string naming a direction).
Input. *%

%*! cost(X,H,C) , anchor_cost(X,H,C)
The human work (integer hundredths of a second) that hosting X on H brings, with H
built at a spot or in place as the anchor; minimised.
Input. *%

%*! cut(K,X,H)
Cut K: the hosts (X,H) of K may not all hold (strategies already found, flats that
cannot be joined).
Input. *%

%*! at(E,T)
Element E is placed T-th; the anchor at 0.
Output. *%

%*! approach(E,D)
Element E moves along approach D (when its rules name approaches).
Output. *%

%*! neighbour(E,F) , element(E) , approach_option(E,D) , placed(E,T) , before(O,E) , follows(E) , step(T)
Elements joined by a bracket hosted on one of them; the elements; E's possible
approaches; E is in place by step T; O is in place before E moves; E moves after a
neighbour; the steps. Internal.
Output (derived). *%

%*! _mating(E)
Assumption: E's mating rules hold (the explanation of "no order" drops them). Internal.
Input (externals). *%
