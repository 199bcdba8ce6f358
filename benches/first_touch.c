/* First-touch cost of anonymous memory (docs/performance.md, "First touch of memory"):
 *   cc -O2 benches/first_touch.c -o /tmp/first_touch && /tmp/first_touch 2000 0
 * maps MB megabytes, optionally madvises huge pages (second argument 1), and times a first and a
 * second memset over them. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>
static double now(){struct timespec t;clock_gettime(CLOCK_MONOTONIC,&t);return t.tv_sec+t.tv_nsec*1e-9;}
int main(int argc,char**argv){size_t n=(size_t)atol(argv[1])<<20;int huge=atoi(argv[2]);
char*p=mmap(0,n,PROT_READ|PROT_WRITE,MAP_PRIVATE|MAP_ANONYMOUS,-1,0);
if(huge)madvise(p,n,MADV_HUGEPAGE);
double t=now();memset(p,1,n);double t1=now();memset(p,2,n);double t2=now();
printf("%zu MB huge=%d first touch %.3f s (%.2f GB/s), second %.3f s\n",n>>20,huge,t1-t,n/1e9/(t1-t),t2-t1);}
