% The paper's three queries over semap's OWL export, answered from the RDF triples alone with
% SWI-Prolog's semweb library (a real client of the file, not semap's parser):
%   swipl tools/prolog/map_queries.pl MAP.owl
% prints one line per answer: "doors_with_two_or_more_handles NAME",
% "containers_with_handle_and_knob NAME", "surface NAME CounterTop|Table".
:- use_module(library(semweb/rdf_db)).
:- use_module(library(semweb/rdfs)).
:- initialization(main, main).

kr(Local, IRI) :- atom_concat('http://ias.cs.tum.edu/kb/knowrob.owl#', Local, IRI).

local_name(IRI, Name) :- sub_atom(IRI, B, 1, _, '#'), !, B1 is B + 1, sub_atom(IRI, B1, _, 0, Name).

of_class(X, Class) :- kr(Class, C), rdfs_individual_of(X, C).

number_of(X, Property, Value) :-
    kr(Property, P), rdf(X, P, Literal), literal_number(Literal, Value).
literal_number(literal(type(_, A)), V) :- atom_number(A, V).
literal_number(literal(A), V) :- atom(A), atom_number(A, V).

part(X, P) :- kr(properPhysicalParts, Parts), rdf(X, Parts, P).
part_of_type(X, Class) :- part(X, P), (of_class(P, Class) -> true ; part_of_type(P, Class)).

% The pose an object was perceived at: its RotationMatrix3D.
pose(X, M) :-
    kr(objectActedOn, Acted), kr(eventOccursAt, At), rdf(E, Acted, X), rdf(E, At, M).
entry(M, Name, V) :- number_of(M, Name, V).

doors_with_two_handles(D) :-
    of_class(D, 'Door'),
    aggregate_all(count, (part(D, H), of_class(H, 'Handle')), N), N >= 2.

container_with_handle_and_knob(C) :-
    of_class(C, 'StorageConstruct'),
    once(part_of_type(C, 'Handle')), once(part_of_type(C, 'ControlKnob')).

% Boxes stand upright (z up): the top is the centre's height plus half the height.
top(X, Top) :- pose(X, M), entry(M, m23, Z), number_of(X, heightOfObject, H), Top is Z + H / 2.

below(S, C) :-
    of_class(C, 'StorageConstruct'),
    top(S, SurfaceTop), top(C, Top), Top =< SurfaceTop + 0.01, SurfaceTop - Top =< 1.0,
    pose(S, M), pose(C, N),
    entry(M, m03, SX), entry(M, m13, SY), entry(M, m00, R00), entry(M, m10, R10), entry(M, m01, R01), entry(M, m11, R11),
    entry(N, m03, CX), entry(N, m13, CY),
    DX is CX - SX, DY is CY - SY, QX is R00 * DX + R10 * DY, QY is R01 * DX + R11 * DY,
    number_of(S, depthOfObject, D), number_of(S, widthOfObject, W),
    abs(QX) =< D / 2 + 0.05, abs(QY) =< W / 2 + 0.05.

surface(S, Answer) :-
    (of_class(S, 'CounterTop') ; of_class(S, 'Table')),
    (once(below(S, _)) -> Answer = 'CounterTop' ; Answer = 'Table').

main :-
    current_prolog_flag(argv, [File|_]),
    rdf_load(File, [format(xml), silent(true)]),
    forall(doors_with_two_handles(D), (local_name(D, N), format("doors_with_two_or_more_handles ~w~n", [N]))),
    forall(container_with_handle_and_knob(C), (local_name(C, N), format("containers_with_handle_and_knob ~w~n", [N]))),
    forall(surface(S, A), (local_name(S, N), format("surface ~w ~w~n", [N, A]))).
